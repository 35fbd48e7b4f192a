//! Running statements (blocks, `if`, `switch`, loops, stores, calls) and the check,
//! before any run, that a function and all it calls use only what the interpreter has.

use naga::{Expression, Handle, Statement};

use super::value::{ElementMut, Result, Root, Scalar, Value};
use super::{Frame, Interpreter, MAX_ITERATIONS, Run};

/// How a statement ended.
pub enum Flow {
    Next,
    Break,
    Continue,
    Return(Option<Value>),
}

impl Interpreter<'_> {
    pub(super) fn block(&self, run: &mut Run, frame: &mut Frame, block: &naga::Block) -> Result<Flow> {
        for statement in block.iter() {
            match self.statement(run, frame, statement)? {
                Flow::Next => {}
                other => return Ok(other),
            }
        }
        Ok(Flow::Next)
    }

    fn statement(&self, run: &mut Run, frame: &mut Frame, statement: &Statement) -> Result<Flow> {
        match *statement {
            Statement::Emit(ref range) => {
                for h in range.clone() {
                    frame.values[h.index()] = None;
                    self.expression(run, frame, h)?;
                }
            }
            Statement::Block(ref block) => return self.block(run, frame, block),
            Statement::If { condition, ref accept, ref reject } => {
                let taken = if self.expression(run, frame, condition)?.bool()? { accept } else { reject };
                return self.block(run, frame, taken);
            }
            Statement::Switch { selector, ref cases } => return self.switch(run, frame, selector, cases),
            Statement::Loop { ref body, ref continuing, break_if } => loop {
                run.iterations += 1;
                if run.iterations > MAX_ITERATIONS {
                    return Err(format!("loops run more than {MAX_ITERATIONS} times in one call"));
                }
                match self.block(run, frame, body)? {
                    Flow::Break => break,
                    Flow::Return(value) => return Ok(Flow::Return(value)),
                    Flow::Next | Flow::Continue => {}
                }
                if let Flow::Return(value) = self.block(run, frame, continuing)? {
                    return Ok(Flow::Return(value));
                }
                if let Some(condition) = break_if
                    && self.expression(run, frame, condition)?.bool()?
                {
                    break;
                }
            },
            Statement::Break => return Ok(Flow::Break),
            Statement::Continue => return Ok(Flow::Continue),
            Statement::Return { value } => {
                let value = value.map(|v| self.expression(run, frame, v)).transpose()?;
                return Ok(Flow::Return(value));
            }
            Statement::Store { pointer, value } => {
                let (pointer, value) =
                    (self.expression(run, frame, pointer)?, self.expression(run, frame, value)?);
                store(run, frame, &pointer, value)?;
            }
            Statement::Call { function, ref arguments, result } => {
                let mut values = Vec::with_capacity(arguments.len());
                for &a in arguments {
                    values.push(self.expression(run, frame, a)?);
                }
                let returned = self.call(run, function, values)?;
                if let (Some(result), Some(returned)) = (result, returned) {
                    frame.values[result.index()] = Some(returned);
                }
            }
            ref other => return Err(statement_name(other)),
        }
        Ok(Flow::Next)
    }

    fn switch(
        &self,
        run: &mut Run,
        frame: &mut Frame,
        selector: Handle<Expression>,
        cases: &[naga::SwitchCase],
    ) -> Result<Flow> {
        let selected = self.expression(run, frame, selector)?.scalar()?;
        let matches = |value: &naga::SwitchValue| match (*value, selected) {
            (naga::SwitchValue::I32(v), Scalar::I(s)) => v == s,
            (naga::SwitchValue::U32(v), Scalar::U(s)) => v == s,
            _ => false,
        };
        let start = cases
            .iter()
            .position(|c| matches(&c.value))
            .or_else(|| cases.iter().position(|c| c.value == naga::SwitchValue::Default));
        let Some(start) = start else { return Ok(Flow::Next) };
        for case in &cases[start..] {
            match self.block(run, frame, &case.body)? {
                Flow::Break => return Ok(Flow::Next),
                Flow::Next if case.fall_through => continue,
                Flow::Next => return Ok(Flow::Next),
                other => return Ok(other),
            }
        }
        Ok(Flow::Next)
    }
}

/// The variable a pointer's root names.
fn root<'a>(run: &'a mut Run, frame: &'a mut Frame, root: &Root) -> Result<&'a mut Value> {
    match *root {
        Root::Local(i) => frame.locals.get_mut(i),
        Root::Global(i) => run.privates.get_mut(i),
    }
    .ok_or_else(|| "a pointer to no variable".to_string())
}

/// The value `pointer` points to.
pub(super) fn load(run: &mut Run, frame: &mut Frame, pointer: &Value) -> Result<Value> {
    let Value::Pointer(r, path) = pointer else { return Err("a load of a value that is no pointer".into()) };
    let mut value = root(run, frame, r)?.clone();
    for &index in path {
        value = value.element(index as usize)?;
    }
    Ok(value)
}

/// Stores `value` where `pointer` points.
fn store(run: &mut Run, frame: &mut Frame, pointer: &Value, value: Value) -> Result<()> {
    let Value::Pointer(r, path) = pointer else {
        return Err("a store through a value that is no pointer".into());
    };
    let mut slot = ElementMut::Value(root(run, frame, r)?);
    for &index in path {
        slot = match slot {
            ElementMut::Value(v) => v.element_mut(index as usize)?,
            ElementMut::Scalar(_) => return Err("an index into a scalar".into()),
        };
    }
    match slot {
        ElementMut::Value(v) => *v = value,
        ElementMut::Scalar(s) => *s = value.scalar()?,
    }
    Ok(())
}

/// Refuses, by name, the first thing in `entry` or a function it calls that the
/// interpreter does not run.
pub(super) fn check_supported(module: &naga::Module, entry: Handle<naga::Function>) -> Result<()> {
    let mut seen = vec![entry];
    let mut next = 0;
    while next < seen.len() {
        let function = &module.functions[seen[next]];
        let name = function.name.as_deref().unwrap_or("a function");
        for (_, expression) in function.expressions.iter() {
            let supported = match *expression {
                Expression::Math { fun, .. } => super::math::supported(fun),
                Expression::Literal(
                    naga::Literal::F16(_)
                    | naga::Literal::U16(_)
                    | naga::Literal::I16(_)
                    | naga::Literal::U64(_)
                    | naga::Literal::I64(_),
                ) => false,
                Expression::Literal(_)
                | Expression::Constant(_)
                | Expression::ZeroValue(_)
                | Expression::Compose { .. }
                | Expression::Access { .. }
                | Expression::AccessIndex { .. }
                | Expression::Splat { .. }
                | Expression::Swizzle { .. }
                | Expression::FunctionArgument(_)
                | Expression::GlobalVariable(_)
                | Expression::LocalVariable(_)
                | Expression::Load { .. }
                | Expression::Unary { .. }
                | Expression::Binary { .. }
                | Expression::Select { .. }
                | Expression::Relational { .. }
                | Expression::As { .. }
                | Expression::CallResult(_) => true,
                _ => false,
            };
            if !supported {
                let what = match *expression {
                    Expression::Math { fun, .. } => {
                        format!("the built-in `{}`", super::math::builtin_name(fun))
                    }
                    ref other => expression_name(other),
                };
                return Err(format!(
                    "`{name}` uses {what}, which the f64 reference's interpreter does not evaluate \
                     (src/reference/wgsl_eval/ lists what it does)"
                ));
            }
        }
        check_statements(module, &function.body, name, &mut seen)?;
        next += 1;
    }
    Ok(())
}

fn check_statements(
    module: &naga::Module,
    block: &naga::Block,
    name: &str,
    seen: &mut Vec<Handle<naga::Function>>,
) -> Result<()> {
    for statement in block.iter() {
        match *statement {
            Statement::Emit(_)
            | Statement::Break
            | Statement::Continue
            | Statement::Return { .. }
            | Statement::Store { .. } => {}
            Statement::Block(ref b) => check_statements(module, b, name, seen)?,
            Statement::If { ref accept, ref reject, .. } => {
                check_statements(module, accept, name, seen)?;
                check_statements(module, reject, name, seen)?;
            }
            Statement::Switch { ref cases, .. } => {
                for case in cases {
                    check_statements(module, &case.body, name, seen)?;
                }
            }
            Statement::Loop { ref body, ref continuing, .. } => {
                check_statements(module, body, name, seen)?;
                check_statements(module, continuing, name, seen)?;
            }
            Statement::Call { function, .. } => {
                if !seen.contains(&function) {
                    seen.push(function);
                }
            }
            ref other => {
                return Err(format!(
                    "`{name}` uses {}, which the f64 reference's interpreter does not run",
                    statement_name(other)
                ));
            }
        }
    }
    Ok(())
}

/// What an expression is, for messages.
pub fn expression_name(e: &Expression) -> String {
    let debug = format!("{e:?}");
    let kind = debug.split(|c: char| !c.is_alphanumeric()).next().unwrap_or("an expression");
    match e {
        Expression::ImageSample { .. } | Expression::ImageLoad { .. } | Expression::ImageQuery { .. } => {
            "a texture".to_string()
        }
        Expression::Derivative { .. } => "a derivative (dpdx, dpdy, fwidth)".to_string(),
        Expression::Override(_) => "an override constant".to_string(),
        Expression::ArrayLength(_) => "arrayLength".to_string(),
        _ => format!("the expression {kind}"),
    }
}

fn statement_name(s: &Statement) -> String {
    match s {
        Statement::Kill => "discard".to_string(),
        Statement::Atomic { .. } | Statement::ImageAtomic { .. } => "an atomic".to_string(),
        Statement::ImageStore { .. } => "a texture store".to_string(),
        other => {
            let debug = format!("{other:?}");
            format!("the statement {}", debug.split(|c: char| !c.is_alphanumeric()).next().unwrap_or("?"))
        }
    }
}
