//! An interpreter of naga's IR in f64: the f64 reference evaluates the scene's own
//! implicit functions (docs/design.md §17.6) with it, so that their roots are found to
//! the last bit of f64 rather than of the GPU's f32.
//!
//! It covers what distance functions use: scalar, vector and matrix arithmetic, the
//! math built-ins of `math.rs`, `let`, `var` (local and `var<private>`), constants,
//! `if`, `switch`, loops (at most [`MAX_ITERATIONS`] iterations a call) and calls.
//! [`Interpreter::new`] walks every function the entry calls first and refuses, by
//! name, anything else (textures, derivatives, atomics, ...), so a run never stops
//! halfway on an unknown construct.

mod math;
mod statements;
#[cfg(test)]
mod tests;
mod value;

use naga::{Expression, Handle, TypeInner};

pub use value::Value;
use value::{Result, Root, Scalar, binary, map, unary};

/// The most loop iterations one call of the entry function runs: a function that loops
/// longer is refused as not terminating (a distance function's loops are short).
pub const MAX_ITERATIONS: u64 = 1 << 20;

/// The most nested calls.
const MAX_CALL_DEPTH: usize = 64;

/// Evaluates one function of a module, `fn name(p: vec3<f32>) -> f32`.
pub struct Interpreter<'m> {
    module: &'m naga::Module,
    entry: Handle<naga::Function>,
    /// The module's global expressions (constants' values), evaluated once.
    globals: Vec<Option<Value>>,
}

/// What one call of the entry needs while it runs.
struct Run {
    /// `var<private>` globals, initialised at the start of the call.
    privates: Vec<Value>,
    iterations: u64,
    depth: usize,
}

/// One function call's state.
struct Frame<'f> {
    function: &'f naga::Function,
    arguments: Vec<Value>,
    values: Vec<Option<Value>>,
    locals: Vec<Value>,
}

impl<'m> Interpreter<'m> {
    /// The interpreter of `module`'s function `name`, or why it cannot run it: a
    /// construct it does not cover, named.
    pub fn new(module: &'m naga::Module, name: &str) -> Result<Interpreter<'m>> {
        let entry = module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name))
            .map(|(h, _)| h)
            .ok_or_else(|| format!("no function `{name}`"))?;
        let mut interpreter =
            Interpreter { module, entry, globals: vec![None; module.global_expressions.len()] };
        statements::check_supported(module, entry)?;
        for (handle, _) in module.global_expressions.iter() {
            let value = interpreter.global(handle)?;
            interpreter.globals[handle.index()] = Some(value);
        }
        Ok(interpreter)
    }

    /// The function at `p`.
    pub fn value_at(&self, p: glam::DVec3) -> Result<f64> {
        let mut run = Run { privates: Vec::new(), iterations: 0, depth: 0 };
        for (_, global) in self.module.global_variables.iter() {
            let value = match global.init {
                Some(init) => self.global_value(init)?,
                None => self.zero(global.ty)?,
            };
            run.privates.push(value);
        }
        let point = Value::from_floats(&p.to_array());
        self.call(&mut run, self.entry, vec![point])?.ok_or("the function returned nothing")?.float()
    }

    fn global_value(&self, h: Handle<Expression>) -> Result<Value> {
        self.globals[h.index()].clone().ok_or_else(|| "a constant used before its value".to_string())
    }

    /// A global expression's value (those before it are known).
    fn global(&self, h: Handle<Expression>) -> Result<Value> {
        let expression = &self.module.global_expressions[h];
        let get = |e: Handle<Expression>| self.global_value(e);
        Ok(match *expression {
            Expression::Literal(literal) => literal_value(literal)?,
            Expression::Constant(c) => get(self.module.constants[c].init)?,
            Expression::ZeroValue(ty) => self.zero(ty)?,
            Expression::Compose { ty, ref components } => {
                let parts: Result<Vec<Value>> = components.iter().map(|&c| get(c)).collect();
                self.compose(ty, parts?)?
            }
            Expression::Splat { size, value } => splat(size, &get(value)?)?,
            Expression::Unary { op, expr } => unary(op, &get(expr)?)?,
            Expression::Binary { op, left, right } => binary(op, &get(left)?, &get(right)?)?,
            Expression::As { expr, kind, convert } => cast(&get(expr)?, kind, convert)?,
            Expression::Swizzle { size, vector, pattern } => swizzle(&get(vector)?, size, pattern)?,
            Expression::AccessIndex { base, index } => get(base)?.element(index as usize)?,
            // An override's value is the pipeline's: an implicit file has none to use.
            ref other => return Err(format!("{} in a constant", statements::expression_name(other))),
        })
    }

    /// Calls `function` with `arguments`.
    fn call(
        &self,
        run: &mut Run,
        function: Handle<naga::Function>,
        arguments: Vec<Value>,
    ) -> Result<Option<Value>> {
        if run.depth >= MAX_CALL_DEPTH {
            return Err(format!("calls nested deeper than {MAX_CALL_DEPTH} (recursion?)"));
        }
        let f = &self.module.functions[function];
        let mut locals = Vec::with_capacity(f.local_variables.len());
        for (_, local) in f.local_variables.iter() {
            locals.push(self.zero(local.ty)?);
        }
        let mut frame = Frame { function: f, arguments, values: vec![None; f.expressions.len()], locals };
        // naga keeps an initialiser with the variable only when it is constant and not
        // inside a loop (else it is a `Store` where the `var` stands): set it now.
        for (h, local) in f.local_variables.iter() {
            if let Some(init) = local.init {
                frame.locals[h.index()] = self.expression(run, &mut frame, init)?;
            }
        }
        run.depth += 1;
        let flow = self.block(run, &mut frame, &f.body);
        run.depth -= 1;
        match flow? {
            statements::Flow::Return(value) => Ok(value),
            _ => Ok(None),
        }
    }

    /// The value of expression `h` of the running function: computed once, or again at
    /// each `Emit` of it.
    fn expression(&self, run: &mut Run, frame: &mut Frame, h: Handle<Expression>) -> Result<Value> {
        if let Some(value) = &frame.values[h.index()] {
            return Ok(value.clone());
        }
        let value = self.compute(run, frame, h)?;
        frame.values[h.index()] = Some(value.clone());
        Ok(value)
    }

    fn compute(&self, run: &mut Run, frame: &mut Frame, h: Handle<Expression>) -> Result<Value> {
        let expression = &frame.function.expressions[h];
        let mut get = |e: Handle<Expression>| self.expression(run, frame, e);
        Ok(match *expression {
            Expression::Literal(literal) => literal_value(literal)?,
            Expression::Constant(c) => self.global_value(self.module.constants[c].init)?,
            Expression::ZeroValue(ty) => self.zero(ty)?,
            Expression::Compose { ty, ref components } => {
                let mut parts = Vec::with_capacity(components.len());
                for &c in components {
                    parts.push(get(c)?);
                }
                self.compose(ty, parts)?
            }
            Expression::Access { base, index } => {
                let index = match get(index)?.scalar()? {
                    Scalar::I(i) => i.max(0) as u32,
                    Scalar::U(u) => u,
                    other => return Err(format!("an index {other:?}")),
                };
                access(get(base)?, index)?
            }
            Expression::AccessIndex { base, index } => access(get(base)?, index)?,
            Expression::Splat { size, value } => splat(size, &get(value)?)?,
            Expression::Swizzle { size, vector, pattern } => swizzle(&get(vector)?, size, pattern)?,
            Expression::FunctionArgument(i) => {
                frame.arguments.get(i as usize).cloned().ok_or("a missing argument")?
            }
            Expression::GlobalVariable(g) => Value::Pointer(Root::Global(g.index()), Vec::new()),
            Expression::LocalVariable(l) => Value::Pointer(Root::Local(l.index()), Vec::new()),
            Expression::Load { pointer } => {
                let pointer = get(pointer)?;
                statements::load(run, frame, &pointer)?
            }
            Expression::Unary { op, expr } => unary(op, &get(expr)?)?,
            Expression::Binary { op, left, right } => {
                let (a, b) = (get(left)?, get(right)?);
                binary(op, &a, &b)?
            }
            Expression::Select { condition, accept, reject } => {
                let (c, a, r) = (get(condition)?, get(accept)?, get(reject)?);
                select(&c, &a, &r)?
            }
            Expression::Relational { fun, argument } => relational(fun, &get(argument)?)?,
            Expression::Math { fun, arg, arg1, arg2, arg3 } => {
                let mut args = vec![get(arg)?];
                for extra in [arg1, arg2, arg3].into_iter().flatten() {
                    args.push(get(extra)?);
                }
                math::call(fun, &args)?
            }
            Expression::As { expr, kind, convert } => cast(&get(expr)?, kind, convert)?,
            Expression::CallResult(_) => return Err("a call's result used before the call".into()),
            ref other => return Err(statements::expression_name(other)),
        })
    }

    /// The zero value of `ty`.
    fn zero(&self, ty: Handle<naga::Type>) -> Result<Value> {
        let scalar_zero = |s: naga::Scalar| match s.kind {
            naga::ScalarKind::Float | naga::ScalarKind::AbstractFloat => Scalar::F(0.0),
            naga::ScalarKind::Sint | naga::ScalarKind::AbstractInt => Scalar::I(0),
            naga::ScalarKind::Uint => Scalar::U(0),
            naga::ScalarKind::Bool => Scalar::B(false),
        };
        Ok(match self.module.types[ty].inner {
            TypeInner::Scalar(s) => Value::Scalar(scalar_zero(s)),
            TypeInner::Vector { size, scalar } => {
                Value::from_components(&vec![scalar_zero(scalar); size as usize])
            }
            TypeInner::Matrix { columns, rows, .. } => {
                Value::Composite(vec![Value::from_floats(&vec![0.0; rows as usize]); columns as usize])
            }
            TypeInner::Array { base, size: naga::ArraySize::Constant(n), .. } => {
                Value::Composite(vec![self.zero(base)?; n.get() as usize])
            }
            TypeInner::Struct { ref members, .. } => {
                Value::Composite(members.iter().map(|m| self.zero(m.ty)).collect::<Result<_>>()?)
            }
            ref other => return Err(format!("a value of type {other:?}")),
        })
    }

    /// A value of `ty` from its parts: a vector's (scalars and vectors, flattened), a
    /// matrix's columns, an array's elements or a struct's members.
    fn compose(&self, ty: Handle<naga::Type>, parts: Vec<Value>) -> Result<Value> {
        Ok(match self.module.types[ty].inner {
            TypeInner::Vector { .. } => {
                let mut components = Vec::with_capacity(4);
                for part in &parts {
                    components.extend_from_slice(part.components()?);
                }
                Value::from_components(&components)
            }
            _ => Value::Composite(parts),
        })
    }
}

fn literal_value(literal: naga::Literal) -> Result<Value> {
    use naga::Literal as L;
    Ok(Value::Scalar(match literal {
        L::F64(x) | L::AbstractFloat(x) => Scalar::F(x),
        L::F32(x) => Scalar::F(f64::from(x)),
        L::U32(u) => Scalar::U(u),
        L::I32(i) => Scalar::I(i),
        L::AbstractInt(i) => Scalar::I(i as i32),
        L::Bool(b) => Scalar::B(b),
        other => return Err(format!("the literal {other:?}")),
    }))
}

/// Component or member `index` of a value, or a pointer to it.
fn access(base: Value, index: u32) -> Result<Value> {
    match base {
        Value::Pointer(root, mut path) => {
            path.push(index);
            Ok(Value::Pointer(root, path))
        }
        value => value.element(index as usize),
    }
}

fn splat(size: naga::VectorSize, value: &Value) -> Result<Value> {
    Ok(Value::from_components(&vec![value.scalar()?; size as usize]))
}

fn swizzle(vector: &Value, size: naga::VectorSize, pattern: [naga::SwizzleComponent; 4]) -> Result<Value> {
    let c = vector.components()?;
    let picked: Result<Vec<Scalar>> = pattern[..size as usize]
        .iter()
        .map(|&p| c.get(p as usize).copied().ok_or_else(|| "a swizzle beyond the vector".to_string()))
        .collect();
    Ok(Value::from_components(&picked?))
}

fn cast(value: &Value, kind: naga::ScalarKind, convert: Option<u8>) -> Result<Value> {
    match convert {
        Some(_) => map(value, |s| s.convert(kind)),
        None => map(value, |s| s.bitcast(kind)),
    }
}

fn select(condition: &Value, accept: &Value, reject: &Value) -> Result<Value> {
    match condition {
        Value::Scalar(Scalar::B(true)) => Ok(accept.clone()),
        Value::Scalar(Scalar::B(false)) => Ok(reject.clone()),
        _ => {
            let (c, a, r) = (condition.components()?, accept.components()?, reject.components()?);
            let picked: Vec<Scalar> = c
                .iter()
                .zip(a.iter().zip(r))
                .map(|(c, (a, r))| if *c == Scalar::B(true) { *a } else { *r })
                .collect();
            Ok(Value::from_components(&picked))
        }
    }
}

fn relational(fun: naga::RelationalFunction, argument: &Value) -> Result<Value> {
    use naga::RelationalFunction as R;
    let c = argument.components()?;
    Ok(match fun {
        R::All => Value::Scalar(Scalar::B(c.iter().all(|s| *s == Scalar::B(true)))),
        R::Any => Value::Scalar(Scalar::B(c.iter().any(|s| *s == Scalar::B(true)))),
        R::IsNan => map(argument, |s| Ok(Scalar::B(s.float()?.is_nan())))?,
        R::IsInf => map(argument, |s| Ok(Scalar::B(s.float()?.is_infinite())))?,
    })
}
