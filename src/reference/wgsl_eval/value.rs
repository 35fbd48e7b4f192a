//! The values the interpreter computes with, and the operations on them that do not
//! depend on where they came from: f32 is computed as f64 (the reference's precision),
//! i32 and u32 wrap as WGSL says.

use naga::{BinaryOperator, ScalarKind, UnaryOperator};

/// One scalar. WGSL's f32 (and abstract floats) are f64 here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar {
    F(f64),
    I(i32),
    U(u32),
    B(bool),
}

/// Where a pointer points: a local variable or a `var<private>`, then a path of
/// component indices into it.
#[derive(Clone, Debug, PartialEq)]
pub enum Root {
    Local(usize),
    Global(usize),
}

/// A value of any type the interpreter handles.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Scalar(Scalar),
    /// A vector of 2 to 4 components.
    Vector(u8, [Scalar; 4]),
    /// A matrix (its columns), an array or a struct (its members).
    Composite(Vec<Value>),
    Pointer(Root, Vec<u32>),
}

pub type Result<T> = std::result::Result<T, String>;

impl Scalar {
    pub fn float(self) -> Result<f64> {
        match self {
            Scalar::F(x) => Ok(x),
            other => Err(format!("expected a float, found {other:?}")),
        }
    }

    fn bool(self) -> Result<bool> {
        match self {
            Scalar::B(b) => Ok(b),
            other => Err(format!("expected a bool, found {other:?}")),
        }
    }

    /// The scalar converted to `kind`, as WGSL's value constructors convert.
    pub fn convert(self, kind: ScalarKind) -> Result<Scalar> {
        let as_f64 = match self {
            Scalar::F(x) => x,
            Scalar::I(i) => f64::from(i),
            Scalar::U(u) => f64::from(u),
            Scalar::B(b) => f64::from(u8::from(b)),
        };
        Ok(match kind {
            ScalarKind::Float | ScalarKind::AbstractFloat => Scalar::F(as_f64),
            // Float to integer saturates and truncates, as WGSL's conversions do.
            ScalarKind::Sint | ScalarKind::AbstractInt => match self {
                Scalar::U(u) => Scalar::I(u as i32),
                _ => Scalar::I(as_f64 as i32),
            },
            ScalarKind::Uint => match self {
                Scalar::I(i) => Scalar::U(i as u32),
                _ => Scalar::U(as_f64 as u32),
            },
            ScalarKind::Bool => Scalar::B(as_f64 != 0.0),
        })
    }

    /// The scalar's bits as `kind` (`bitcast`), a float through its f32 bits.
    pub fn bitcast(self, kind: ScalarKind) -> Result<Scalar> {
        let bits = match self {
            Scalar::F(x) => (x as f32).to_bits(),
            Scalar::I(i) => i as u32,
            Scalar::U(u) => u,
            Scalar::B(_) => return Err("a bitcast of a bool".into()),
        };
        Ok(match kind {
            ScalarKind::Float | ScalarKind::AbstractFloat => Scalar::F(f64::from(f32::from_bits(bits))),
            ScalarKind::Sint | ScalarKind::AbstractInt => Scalar::I(bits as i32),
            ScalarKind::Uint => Scalar::U(bits),
            ScalarKind::Bool => return Err("a bitcast to bool".into()),
        })
    }
}

impl Value {
    pub fn scalar(&self) -> Result<Scalar> {
        match self {
            Value::Scalar(s) => Ok(*s),
            other => Err(format!("expected a scalar, found {other:?}")),
        }
    }

    pub fn float(&self) -> Result<f64> {
        self.scalar()?.float()
    }

    pub fn bool(&self) -> Result<bool> {
        self.scalar()?.bool()
    }

    /// The components of a scalar (one) or a vector.
    pub fn components(&self) -> Result<&[Scalar]> {
        match self {
            Value::Scalar(s) => Ok(std::slice::from_ref(s)),
            Value::Vector(n, c) => Ok(&c[..usize::from(*n)]),
            other => Err(format!("expected a scalar or vector, found {other:?}")),
        }
    }

    /// A vector of `components` (a scalar when there is one).
    pub fn from_components(components: &[Scalar]) -> Value {
        if components.len() == 1 {
            return Value::Scalar(components[0]);
        }
        let mut c = [Scalar::F(0.0); 4];
        c[..components.len()].copy_from_slice(components);
        Value::Vector(components.len() as u8, c)
    }

    /// The floats of a scalar or vector.
    pub fn floats(&self) -> Result<Vec<f64>> {
        self.components()?.iter().map(|s| s.float()).collect()
    }

    pub fn from_floats(values: &[f64]) -> Value {
        let scalars: Vec<Scalar> = values.iter().map(|&x| Scalar::F(x)).collect();
        Value::from_components(&scalars)
    }

    /// Component or member `index`.
    pub fn element(&self, index: usize) -> Result<Value> {
        match self {
            Value::Vector(n, c) if index < usize::from(*n) => Ok(Value::Scalar(c[index])),
            Value::Composite(members) if index < members.len() => Ok(members[index].clone()),
            other => Err(format!("index {index} is out of range of {other:?}")),
        }
    }

    /// The slot of component or member `index`, to store into.
    pub fn element_mut(&mut self, index: usize) -> Result<ElementMut<'_>> {
        let len = match self {
            Value::Vector(n, _) => usize::from(*n),
            Value::Composite(members) => members.len(),
            _ => 0,
        };
        if index >= len {
            return Err(format!("index {index} is out of range of {self:?}"));
        }
        match self {
            Value::Vector(_, c) => Ok(ElementMut::Scalar(&mut c[index])),
            Value::Composite(members) => Ok(ElementMut::Value(&mut members[index])),
            _ => Err("an index into a scalar".into()),
        }
    }
}

/// A place inside a value.
pub enum ElementMut<'a> {
    Scalar(&'a mut Scalar),
    Value(&'a mut Value),
}

/// `f` on each component, broadcasting a scalar against a vector.
pub fn zip(a: &Value, b: &Value, f: impl Fn(Scalar, Scalar) -> Result<Scalar>) -> Result<Value> {
    let (x, y) = (a.components()?, b.components()?);
    let n = x.len().max(y.len());
    if x.len() != y.len() && x.len() != 1 && y.len() != 1 {
        return Err(format!("operands of {} and {} components", x.len(), y.len()));
    }
    let pick = |s: &[Scalar], i: usize| if s.len() == 1 { s[0] } else { s[i] };
    let out: Result<Vec<Scalar>> = (0..n).map(|i| f(pick(x, i), pick(y, i))).collect();
    Ok(Value::from_components(&out?))
}

/// `f` on each component.
pub fn map(a: &Value, f: impl Fn(Scalar) -> Result<Scalar>) -> Result<Value> {
    let out: Result<Vec<Scalar>> = a.components()?.iter().map(|&s| f(s)).collect();
    Ok(Value::from_components(&out?))
}

/// `f` on each float component.
pub fn map_float(a: &Value, f: impl Fn(f64) -> f64) -> Result<Value> {
    map(a, |s| Ok(Scalar::F(f(s.float()?))))
}

pub fn unary(op: UnaryOperator, a: &Value) -> Result<Value> {
    map(a, |s| {
        Ok(match (op, s) {
            (UnaryOperator::Negate, Scalar::F(x)) => Scalar::F(-x),
            (UnaryOperator::Negate, Scalar::I(i)) => Scalar::I(i.wrapping_neg()),
            (UnaryOperator::LogicalNot, Scalar::B(b)) => Scalar::B(!b),
            (UnaryOperator::BitwiseNot, Scalar::I(i)) => Scalar::I(!i),
            (UnaryOperator::BitwiseNot, Scalar::U(u)) => Scalar::U(!u),
            (op, s) => return Err(format!("{op:?} of {s:?}")),
        })
    })
}

pub fn binary(op: BinaryOperator, a: &Value, b: &Value) -> Result<Value> {
    use BinaryOperator as B;
    if op == B::Multiply && (matches!(a, Value::Composite(_)) || matches!(b, Value::Composite(_))) {
        return matrix_multiply(a, b);
    }
    zip(a, b, |x, y| {
        Ok(match (x, y) {
            (Scalar::F(x), Scalar::F(y)) => match op {
                B::Add => Scalar::F(x + y),
                B::Subtract => Scalar::F(x - y),
                B::Multiply => Scalar::F(x * y),
                B::Divide => Scalar::F(x / y),
                // WGSL's % of floats truncates, as C's fmod does.
                B::Modulo => Scalar::F(x - y * (x / y).trunc()),
                _ => compare(op, x.partial_cmp(&y), x == y)?,
            },
            (Scalar::I(x), Scalar::I(y)) => match op {
                B::Add => Scalar::I(x.wrapping_add(y)),
                B::Subtract => Scalar::I(x.wrapping_sub(y)),
                B::Multiply => Scalar::I(x.wrapping_mul(y)),
                // Division by zero gives the dividend, as WGSL specifies.
                B::Divide => Scalar::I(if y == 0 { x } else { x.wrapping_div(y) }),
                B::Modulo => Scalar::I(if y == 0 { 0 } else { x.wrapping_rem(y) }),
                B::And => Scalar::I(x & y),
                B::InclusiveOr => Scalar::I(x | y),
                B::ExclusiveOr => Scalar::I(x ^ y),
                _ => compare(op, x.partial_cmp(&y), x == y)?,
            },
            (Scalar::U(x), Scalar::U(y)) => match op {
                B::Add => Scalar::U(x.wrapping_add(y)),
                B::Subtract => Scalar::U(x.wrapping_sub(y)),
                B::Multiply => Scalar::U(x.wrapping_mul(y)),
                B::Divide => Scalar::U(if y == 0 { x } else { x / y }),
                B::Modulo => Scalar::U(if y == 0 { 0 } else { x % y }),
                B::And => Scalar::U(x & y),
                B::InclusiveOr => Scalar::U(x | y),
                B::ExclusiveOr => Scalar::U(x ^ y),
                B::ShiftLeft => Scalar::U(x << (y & 31)),
                B::ShiftRight => Scalar::U(x >> (y & 31)),
                _ => compare(op, x.partial_cmp(&y), x == y)?,
            },
            (Scalar::I(x), Scalar::U(y)) => match op {
                B::ShiftLeft => Scalar::I(x << (y & 31)),
                B::ShiftRight => Scalar::I(x >> (y & 31)),
                _ => return Err(format!("{op:?} of i32 and u32")),
            },
            (Scalar::B(x), Scalar::B(y)) => match op {
                B::LogicalAnd | B::And => Scalar::B(x && y),
                B::LogicalOr | B::InclusiveOr => Scalar::B(x || y),
                B::ExclusiveOr | B::NotEqual => Scalar::B(x != y),
                B::Equal => Scalar::B(x == y),
                _ => return Err(format!("{op:?} of bools")),
            },
            (x, y) => return Err(format!("{op:?} of {x:?} and {y:?}")),
        })
    })
}

fn compare(op: BinaryOperator, order: Option<std::cmp::Ordering>, equal: bool) -> Result<Scalar> {
    use std::cmp::Ordering::{Greater, Less};
    Ok(Scalar::B(match op {
        BinaryOperator::Equal => equal,
        BinaryOperator::NotEqual => !equal,
        BinaryOperator::Less => order == Some(Less),
        BinaryOperator::LessEqual => order.is_some_and(|o| o != Greater),
        BinaryOperator::Greater => order == Some(Greater),
        BinaryOperator::GreaterEqual => order.is_some_and(|o| o != Less),
        op => return Err(format!("{op:?} of these operands")),
    }))
}

/// Matrix times vector, vector times matrix, matrix times matrix, and a matrix scaled.
fn matrix_multiply(a: &Value, b: &Value) -> Result<Value> {
    let columns = |m: &Value| -> Result<Vec<Vec<f64>>> {
        match m {
            Value::Composite(cols) => cols.iter().map(Value::floats).collect(),
            other => Err(format!("expected a matrix, found {other:?}")),
        }
    };
    let column_value =
        |cols: Vec<Vec<f64>>| Value::Composite(cols.iter().map(|c| Value::from_floats(c)).collect());
    match (a, b) {
        (Value::Composite(_), Value::Scalar(s)) | (Value::Scalar(s), Value::Composite(_)) => {
            let m = if matches!(a, Value::Composite(_)) { a } else { b };
            let k = s.float()?;
            Ok(column_value(columns(m)?.into_iter().map(|c| c.iter().map(|x| x * k).collect()).collect()))
        }
        (Value::Composite(_), Value::Vector(..)) => {
            let (m, v) = (columns(a)?, b.floats()?);
            let rows = m.first().map_or(0, Vec::len);
            let out: Vec<f64> = (0..rows).map(|r| m.iter().zip(&v).map(|(c, x)| c[r] * x).sum()).collect();
            Ok(Value::from_floats(&out))
        }
        (Value::Vector(..), Value::Composite(_)) => {
            let (v, m) = (a.floats()?, columns(b)?);
            let out: Vec<f64> = m.iter().map(|c| c.iter().zip(&v).map(|(x, y)| x * y).sum()).collect();
            Ok(Value::from_floats(&out))
        }
        (Value::Composite(_), Value::Composite(_)) => {
            let (m, n) = (columns(a)?, columns(b)?);
            let rows = m.first().map_or(0, Vec::len);
            let product = n
                .iter()
                .map(|col| (0..rows).map(|r| m.iter().zip(col).map(|(c, x)| c[r] * x).sum()).collect())
                .collect();
            Ok(column_value(product))
        }
        _ => Err("a product of these operands".into()),
    }
}
