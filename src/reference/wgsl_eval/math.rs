//! WGSL's math built-ins in f64: what distance functions use. Any other built-in is
//! refused by name ([`supported`]), before a function is run.

use naga::MathFunction as M;

use super::value::{Result, Scalar, Value, map, map_float, zip};

/// Whether the interpreter has `fun`.
pub fn supported(fun: M) -> bool {
    use M::*;
    matches!(
        fun,
        Abs | Min
            | Max
            | Clamp
            | Saturate
            | Cos
            | Cosh
            | Sin
            | Sinh
            | Tan
            | Tanh
            | Acos
            | Asin
            | Atan
            | Atan2
            | Asinh
            | Acosh
            | Atanh
            | Radians
            | Degrees
            | Ceil
            | Floor
            | Round
            | Fract
            | Trunc
            | Exp
            | Exp2
            | Log
            | Log2
            | Pow
            | Dot
            | Cross
            | Distance
            | Length
            | Normalize
            | FaceForward
            | Reflect
            | Refract
            | Transpose
            | Determinant
            | Ldexp
            | Sign
            | Fma
            | Mix
            | Step
            | SmoothStep
            | Sqrt
            | InverseSqrt
    )
}

/// The built-ins that are one f64 function applied to each component.
fn per_component(fun: M) -> Option<fn(f64) -> f64> {
    Some(match fun {
        M::Saturate => |x| x.clamp(0.0, 1.0),
        M::Cos => f64::cos,
        M::Cosh => f64::cosh,
        M::Sin => f64::sin,
        M::Sinh => f64::sinh,
        M::Tan => f64::tan,
        M::Tanh => f64::tanh,
        M::Acos => f64::acos,
        M::Asin => f64::asin,
        M::Atan => f64::atan,
        M::Asinh => f64::asinh,
        M::Acosh => f64::acosh,
        M::Atanh => f64::atanh,
        M::Radians => f64::to_radians,
        M::Degrees => f64::to_degrees,
        M::Ceil => f64::ceil,
        M::Floor => f64::floor,
        // WGSL rounds halves to even.
        M::Round => f64::round_ties_even,
        M::Fract => |x| x - x.floor(),
        M::Trunc => f64::trunc,
        M::Exp => f64::exp,
        M::Exp2 => f64::exp2,
        M::Log => f64::ln,
        M::Log2 => f64::log2,
        M::Sqrt => f64::sqrt,
        M::InverseSqrt => |x| 1.0 / x.sqrt(),
        _ => return None,
    })
}

/// `fun` of `args`.
pub fn call(fun: M, args: &[Value]) -> Result<Value> {
    let arg = |i: usize| args.get(i).ok_or_else(|| format!("{fun:?} is missing argument {i}"));
    if let Some(f) = per_component(fun) {
        return map_float(arg(0)?, f);
    }
    let (a, b, c) = (arg(0), arg(1), arg(2));
    Ok(match fun {
        M::Abs => map(a?, |s| {
            Ok(match s {
                Scalar::F(x) => Scalar::F(x.abs()),
                Scalar::I(i) => Scalar::I(i.wrapping_abs()),
                other => other,
            })
        })?,
        M::Min => zip(a?, b?, |x, y| min_max(x, y, false))?,
        M::Max => zip(a?, b?, |x, y| min_max(x, y, true))?,
        M::Clamp => {
            let low = zip(a?, b?, |x, y| min_max(x, y, true))?;
            zip(&low, c?, |x, y| min_max(x, y, false))?
        }
        M::Atan2 => floats2(a?, b?, f64::atan2)?,
        M::Pow => floats2(a?, b?, f64::powf)?,
        M::Sign => map(a?, |s| {
            Ok(match s {
                Scalar::F(x) => Scalar::F(if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }),
                Scalar::I(i) => Scalar::I(i.signum()),
                other => other,
            })
        })?,
        M::Step => floats2(a?, b?, |edge, x| if x >= edge { 1.0 } else { 0.0 })?,
        M::SmoothStep => {
            let (low, high, x) = (a?.floats()?, b?.floats()?, c?.floats()?);
            let pick = |v: &[f64], i: usize| if v.len() == 1 { v[0] } else { v[i] };
            let out: Vec<f64> = (0..x.len())
                .map(|i| {
                    let t = ((x[i] - pick(&low, i)) / (pick(&high, i) - pick(&low, i))).clamp(0.0, 1.0);
                    t * t * (3.0 - 2.0 * t)
                })
                .collect();
            Value::from_floats(&out)
        }
        M::Mix => {
            let (x, y, t) = (a?.floats()?, b?.floats()?, c?.floats()?);
            let pick = |v: &[f64], i: usize| if v.len() == 1 { v[0] } else { v[i] };
            let out: Vec<f64> =
                (0..x.len()).map(|i| x[i] * (1.0 - pick(&t, i)) + y[i] * pick(&t, i)).collect();
            Value::from_floats(&out)
        }
        M::Ldexp => zip(a?, b?, |x, e| {
            let e = match e {
                Scalar::I(i) => i,
                other => return Err(format!("ldexp's exponent {other:?}")),
            };
            Ok(Scalar::F(x.float()? * 2f64.powi(e)))
        })?,
        M::Fma => {
            let ab = zip(a?, b?, |x, y| Ok(Scalar::F(x.float()? * y.float()?)))?;
            zip(&ab, c?, |x, y| Ok(Scalar::F(x.float()? + y.float()?)))?
        }
        other => geometric(other, args)?,
    })
}

/// The built-ins of vectors as a whole.
fn geometric(fun: M, args: &[Value]) -> Result<Value> {
    let floats = |i: usize| -> Result<Vec<f64>> {
        args.get(i).ok_or_else(|| format!("{fun:?} is missing argument {i}"))?.floats()
    };
    Ok(match fun {
        M::Dot => Value::Scalar(Scalar::F(dot(&floats(0)?, &floats(1)?))),
        M::Length => {
            let v = floats(0)?;
            Value::Scalar(Scalar::F(dot(&v, &v).sqrt()))
        }
        M::Distance => {
            let d: Vec<f64> = floats(0)?.iter().zip(floats(1)?).map(|(x, y)| x - y).collect();
            Value::Scalar(Scalar::F(dot(&d, &d).sqrt()))
        }
        M::Normalize => {
            let v = floats(0)?;
            let length = dot(&v, &v).sqrt();
            Value::from_floats(&v.iter().map(|x| x / length).collect::<Vec<_>>())
        }
        M::Cross => {
            let (u, v) = (floats(0)?, floats(1)?);
            if u.len() != 3 || v.len() != 3 {
                return Err("cross of vectors that are not vec3".into());
            }
            Value::from_floats(&[
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ])
        }
        M::FaceForward => {
            let (n, i, r) = (floats(0)?, floats(1)?, floats(2)?);
            let sign = if dot(&r, &i) < 0.0 { 1.0 } else { -1.0 };
            Value::from_floats(&n.iter().map(|x| sign * x).collect::<Vec<_>>())
        }
        M::Reflect => {
            let (i, n) = (floats(0)?, floats(1)?);
            let k = 2.0 * dot(&n, &i);
            Value::from_floats(&i.iter().zip(&n).map(|(x, y)| x - k * y).collect::<Vec<_>>())
        }
        M::Refract => {
            // WGSL: k = 1 - η² (1 - (n·i)²); 0 when k < 0, else η i - (η (n·i) + √k) n.
            let (i, n) = (floats(0)?, floats(1)?);
            let eta = args.get(2).ok_or("refract is missing its ratio")?.float()?;
            let ni = dot(&n, &i);
            let k = 1.0 - eta * eta * (1.0 - ni * ni);
            let out: Vec<f64> = if k < 0.0 {
                vec![0.0; i.len()]
            } else {
                i.iter().zip(&n).map(|(x, y)| eta * x - (eta * ni + k.sqrt()) * y).collect()
            };
            Value::from_floats(&out)
        }
        M::Transpose => {
            let columns = columns(args.first().ok_or("transpose is missing its matrix")?)?;
            let rows = columns.first().map_or(0, Vec::len);
            Value::Composite(
                (0..rows)
                    .map(|r| Value::from_floats(&columns.iter().map(|c| c[r]).collect::<Vec<_>>()))
                    .collect(),
            )
        }
        M::Determinant => {
            let m = columns(args.first().ok_or("determinant is missing its matrix")?)?;
            Value::Scalar(Scalar::F(determinant(&m)?))
        }
        other => return Err(format!("the built-in `{}`", builtin_name(other))),
    })
}

/// A matrix's columns, as floats.
fn columns(matrix: &Value) -> Result<Vec<Vec<f64>>> {
    match matrix {
        Value::Composite(columns) => columns.iter().map(Value::floats).collect(),
        other => Err(format!("expected a matrix, found {other:?}")),
    }
}

/// The determinant of a square matrix given by its columns (2×2 to 4×4), by cofactor
/// expansion along the first column.
fn determinant(m: &[Vec<f64>]) -> Result<f64> {
    let n = m.len();
    if m.iter().any(|c| c.len() != n) || !(1..=4).contains(&n) {
        return Err(format!("determinant of a {n}-column matrix that is not square"));
    }
    if n == 1 {
        return Ok(m[0][0]);
    }
    let mut sum = 0.0;
    for row in 0..n {
        // The minor without column 0 and `row`.
        let minor: Vec<Vec<f64>> = m[1..]
            .iter()
            .map(|c| c.iter().enumerate().filter(|(r, _)| *r != row).map(|(_, x)| *x).collect())
            .collect();
        let sign = if row % 2 == 0 { 1.0 } else { -1.0 };
        sum += sign * m[0][row] * determinant(&minor)?;
    }
    Ok(sum)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn floats2(a: &Value, b: &Value, f: impl Fn(f64, f64) -> f64) -> Result<Value> {
    zip(a, b, |x, y| Ok(Scalar::F(f(x.float()?, y.float()?))))
}

fn min_max(x: Scalar, y: Scalar, max: bool) -> Result<Scalar> {
    Ok(match (x, y) {
        (Scalar::F(a), Scalar::F(b)) => Scalar::F(if max { a.max(b) } else { a.min(b) }),
        (Scalar::I(a), Scalar::I(b)) => Scalar::I(if max { a.max(b) } else { a.min(b) }),
        (Scalar::U(a), Scalar::U(b)) => Scalar::U(if max { a.max(b) } else { a.min(b) }),
        (a, b) => return Err(format!("min/max of {a:?} and {b:?}")),
    })
}

/// The WGSL name of a built-in, for messages (`countOneBits`, from `CountOneBits`).
pub fn builtin_name(fun: M) -> String {
    let debug = format!("{fun:?}");
    let mut chars = debug.chars();
    match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => debug,
    }
}
