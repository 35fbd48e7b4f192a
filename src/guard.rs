//! Where user text meets a dependency that may panic: naga's GLSL and WGSL front ends,
//! its validator and SPIR-V back end, and wgpu's pipeline creation. A panic there is a
//! bug in the dependency, triggered by a shader the user wrote; it must become an error
//! the user reads, not the end of the process (and of the unsaved text in the editor).
//!
//! [`guarded`] runs a closure under `catch_unwind`. While one runs on a thread, the
//! process's panic hook keeps that thread's panic message and place instead of printing
//! them, so a caught panic prints nothing: the error it becomes is the only report.
//! Panics anywhere else print and unwind as they always did.

use std::cell::{Cell, RefCell};
use std::panic::{AssertUnwindSafe, PanicHookInfo};
use std::sync::Once;

/// A panic caught inside a dependency: which one, what it was doing, and what it said.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "internal error in {component} while {stage}: {message}{}\n\
     This is a bug in {component}, not an error in the shader: please report it upstream \
     to the wgpu project's issues, with this shader attached.",
    place.as_ref().map(|p| format!(" (at {p})")).unwrap_or_default()
)]
pub struct InternalError {
    /// The dependency that panicked: `naga` or `wgpu`.
    pub component: &'static str,
    /// What it was doing, as a phrase after "while" ("translating the shader to SPIR-V").
    pub stage: &'static str,
    /// The panic's message.
    pub message: String,
    /// The source place of the panic, relative to the crate registry when it is there
    /// (`naga-30.0.2/src/back/spv/block.rs:3847:25`).
    pub place: Option<String>,
}

thread_local! {
    /// How many [`guarded`] calls are running on this thread.
    static DEPTH: Cell<usize> = const { Cell::new(0) };
    /// The last panic on this thread while [`DEPTH`] > 0: message and place.
    static CAUGHT: RefCell<Option<(String, Option<String>)>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

/// Installs the hook that keeps guarded panics quiet, once per process; every other
/// panic goes to the hook that was there before.
fn install_hook() {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info: &PanicHookInfo<'_>| {
            if DEPTH.with(Cell::get) > 0 {
                let place =
                    info.location().map(|l| format!("{}:{}:{}", short_path(l.file()), l.line(), l.column()));
                CAUGHT.with(|c| *c.borrow_mut() = Some((payload_text(info.payload()), place)));
            } else {
                previous(info);
            }
        }));
    });
}

/// The text of a panic payload (`panic!` gives a `&str` or a `String`).
fn payload_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_string())
}

/// `file` from the crate's name on (`.../registry/src/index.../naga-30.0.2/src/x.rs` is
/// `naga-30.0.2/src/x.rs`): the part an upstream report needs.
fn short_path(file: &str) -> String {
    let parts: Vec<&str> = file.split(['/', '\\']).collect();
    match parts.iter().position(|p| p.starts_with("index.")) {
        Some(k) if k + 1 < parts.len() => parts[k + 1..].join("/"),
        _ => file.to_string(),
    }
}

/// Runs `f`; a panic inside it is returned as an [`InternalError`] of `component` while
/// `stage`, and is not printed.
pub fn guarded<T>(
    component: &'static str,
    stage: &'static str,
    f: impl FnOnce() -> T,
) -> Result<T, InternalError> {
    install_hook();
    DEPTH.with(|d| d.set(d.get() + 1));
    // The closures given here build values from user text and shared GPU handles; after
    // a panic nothing they touched is used again but the device, whose state wgpu keeps
    // behind its own locks.
    let result = std::panic::catch_unwind(AssertUnwindSafe(f));
    DEPTH.with(|d| d.set(d.get() - 1));
    result.map_err(|payload| {
        let (message, place) =
            CAUGHT.with(|c| c.borrow_mut().take()).unwrap_or_else(|| (payload_text(payload.as_ref()), None));
        InternalError { component, stage, message, place }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_with_its_message_and_place() {
        let error = guarded("naga", "testing", || -> u32 { panic!("Expression [{}] is not cached!", 82) })
            .unwrap_err();
        assert_eq!(error.message, "Expression [82] is not cached!");
        assert!(error.place.as_deref().is_some_and(|p| p.starts_with("src/guard.rs:")), "{error:?}");
        let text = error.to_string();
        assert!(text.starts_with("internal error in naga while testing: Expression [82]"), "{text}");
        assert!(text.contains("report it upstream"), "{text}");
    }

    #[test]
    fn a_value_passes_through_and_nesting_unwinds_to_the_inner_guard() {
        assert_eq!(guarded("naga", "adding", || 2 + 2), Ok(4));
        let outer = guarded("wgpu", "outer", || guarded("naga", "inner", || panic!("deep")).map(|()| 1));
        let inner = outer.expect("the outer guard saw no panic").unwrap_err();
        assert_eq!((inner.stage, inner.message.as_str()), ("inner", "deep"));
        // The depth is back to zero: a later guard still catches.
        assert!(guarded("naga", "again", || panic!("again")).is_err());
    }

    #[test]
    fn registry_paths_are_shortened_to_the_crate() {
        assert_eq!(
            short_path(
                "/root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/naga-30.0.2/src/back/spv/block.rs"
            ),
            "naga-30.0.2/src/back/spv/block.rs"
        );
        assert_eq!(short_path("src/guard.rs"), "src/guard.rs");
    }
}
