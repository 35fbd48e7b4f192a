//! Values of the command line's options that more than one command takes.

/// `X,Y`: a mouse position in pixels from the top-left (`render --mouse`,
/// `record --mouse`).
pub fn parse_mouse(text: &str) -> Result<[f32; 2], String> {
    let parse = |s: &str| s.trim().parse::<f32>().ok().filter(|v| v.is_finite());
    match text.split_once(',') {
        Some((x, y)) => match (parse(x), parse(y)) {
            (Some(x), Some(y)) => Ok([x, y]),
            _ => Err(format!("`{text}`: X and Y must be numbers")),
        },
        None => Err(format!("`{text}`: expected X,Y in pixels from the top-left, e.g. 120,40")),
    }
}

/// `X,Y` as two pixel indices.
pub fn parse_pixel(text: &str) -> Result<[u32; 2], String> {
    let parse = |s: &str| s.trim().parse::<u32>().ok();
    match text.split_once(',').map(|(x, y)| (parse(x), parse(y))) {
        Some((Some(x), Some(y))) => Ok([x, y]),
        _ => {
            Err(format!("`{text}`: expected X,Y, the pixel's column and row from the top-left, e.g. 320,180"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mouse_is_two_finite_numbers() {
        assert_eq!(parse_mouse("120,40"), Ok([120.0, 40.0]));
        assert_eq!(parse_mouse(" -1.5 , 2e1 "), Ok([-1.5, 20.0]));
        for bad in ["120", "a,1", "1,b", "inf,1", "1,NaN", ""] {
            assert!(parse_mouse(bad).unwrap_err().contains(&format!("`{bad}`")), "{bad}");
        }
        assert!(parse_mouse("12").unwrap_err().contains("expected X,Y"));
        assert!(parse_mouse("1,x").unwrap_err().contains("must be numbers"));
    }

    #[test]
    fn pixels_are_two_indices() {
        assert_eq!(parse_pixel("320,180"), Ok([320, 180]));
        assert_eq!(parse_pixel(" 3 , 4 "), Ok([3, 4]));
        for bad in ["320", "-1,2", "1.5,2", "a,b", ""] {
            assert!(parse_pixel(bad).is_err(), "{bad}");
        }
    }
}
