//! winit's physical keys as JavaScript's `KeyboardEvent.keyCode`, the index of
//! Shadertoy's keyboard texture (src/keyboard.rs). Physical, so that WASD is where the
//! fingers are on any layout, as browsers report letter codes on a US layout.

use winit::keyboard::KeyCode;

/// The JavaScript key code of `key`, if Shadertoy's shaders could read it.
pub fn js_key_code(key: KeyCode) -> Option<u8> {
    use KeyCode::*;
    let letters = [
        KeyA, KeyB, KeyC, KeyD, KeyE, KeyF, KeyG, KeyH, KeyI, KeyJ, KeyK, KeyL, KeyM, KeyN, KeyO, KeyP, KeyQ,
        KeyR, KeyS, KeyT, KeyU, KeyV, KeyW, KeyX, KeyY, KeyZ,
    ];
    let digits = [Digit0, Digit1, Digit2, Digit3, Digit4, Digit5, Digit6, Digit7, Digit8, Digit9];
    let numpad = [Numpad0, Numpad1, Numpad2, Numpad3, Numpad4, Numpad5, Numpad6, Numpad7, Numpad8, Numpad9];
    let functions = [F1, F2, F3, F4, F5, F6, F7, F8, F9, F10, F11, F12];
    let at = |keys: &[KeyCode], first: u8| keys.iter().position(|k| *k == key).map(|i| first + i as u8);
    if let Some(code) = at(&letters, 65).or_else(|| at(&digits, 48)).or_else(|| at(&numpad, 96)) {
        return Some(code);
    }
    if let Some(code) = at(&functions, 112) {
        return Some(code);
    }
    Some(match key {
        Backspace => 8,
        Tab => 9,
        Enter | NumpadEnter => 13,
        ShiftLeft | ShiftRight => 16,
        ControlLeft | ControlRight => 17,
        AltLeft | AltRight => 18,
        Pause => 19,
        CapsLock => 20,
        Escape => 27,
        Space => 32,
        PageUp => 33,
        PageDown => 34,
        End => 35,
        Home => 36,
        ArrowLeft => 37,
        ArrowUp => 38,
        ArrowRight => 39,
        ArrowDown => 40,
        Insert => 45,
        Delete => 46,
        NumpadMultiply => 106,
        NumpadAdd => 107,
        NumpadSubtract => 109,
        NumpadDecimal => 110,
        NumpadDivide => 111,
        Semicolon => 186,
        Equal => 187,
        Comma => 188,
        Minus => 189,
        Period => 190,
        Slash => 191,
        Backquote => 192,
        BracketLeft => 219,
        Backslash => 220,
        BracketRight => 221,
        Quote => 222,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_have_the_codes_browsers_give_them() {
        use KeyCode::*;
        let codes: Vec<Option<u8>> = [
            KeyA, KeyZ, Digit0, Digit9, Space, ArrowLeft, ArrowUp, ArrowRight, ArrowDown, ShiftLeft, F1, F12,
            Numpad3, Quote,
        ]
        .into_iter()
        .map(js_key_code)
        .collect();
        let want = [65, 90, 48, 57, 32, 37, 38, 39, 40, 16, 112, 123, 99, 222];
        assert_eq!(codes, want.map(Some));
        assert_eq!(js_key_code(Fn), None);
    }
}
