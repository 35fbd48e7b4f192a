//! Pointer arguments into part of a variable, made whole: a pass over the module a
//! front end returns, before it is validated.
//!
//! GLSL passes `out`/`inout` arguments by copy: the callee writes a value that is
//! copied back into the argument when it returns. naga 30's GLSL front end instead
//! passes a vector component, an array element, a matrix column or a struct field
//! (`f(c.x)`, `f(a[1])`, `f(s.field)`) as a pointer into the variable (an access chain),
//! as WGSL does for `f(&a[1])`. naga's SPIR-V writer gives access chains no id of their
//! own, so such a call panics there ("Expression [N] is not cached!", in
//! naga's back/spv/block.rs), after validation passed. Whole variables and swizzles of
//! several components are passed whole already.
//!
//! This pass does the copy GLSL describes: each such argument gets a temporary local,
//! loaded from the access chain before the call and stored back after it, and the call
//! takes the temporary. The chain is one expression, evaluated once, so an index with a
//! side effect (`f(a[i++])`) still runs once. For WGSL it changes nothing either: a
//! function-space pointer parameter can reach only what its argument points at, and
//! WGSL forbids two arguments aliasing memory one of them writes. tests/suite/glsl.rs
//! and tests/suite/shaders.rs run shaders that need it.
//!
//! [`UNPATCHED_ENV`] turns the pass off: naga's own behaviour, to report the bug
//! upstream with, and to test the panic guard (src/guard.rs) on a real panic.

use std::collections::HashMap;

use naga::{Arena, Block, Expression, Function, Handle, LocalVariable, Span, Statement, Type, TypeInner};

/// Set (to anything), shaders are given to naga's back ends as its front ends made them.
pub const UNPATCHED_ENV: &str = "RAYSANDBOX_NAGA_UNPATCHED";

/// Gives every pointer argument that is an access chain a temporary of its own, in every
/// function and entry point of `module`, unless [`UNPATCHED_ENV`] is set.
pub fn copy_out_arguments(module: &mut naga::Module) {
    if std::env::var_os(UNPATCHED_ENV).is_some() {
        return;
    }
    // For each function, the pointee type of each pointer (`out`/`inout`) parameter.
    let pointer_parameters: HashMap<Handle<Function>, Vec<Option<Handle<Type>>>> = module
        .functions
        .iter()
        .map(|(handle, function)| {
            let pointees = function
                .arguments
                .iter()
                .map(|a| match module.types[a.ty].inner {
                    TypeInner::Pointer { base, .. } => Some(base),
                    _ => None,
                })
                .collect();
            (handle, pointees)
        })
        .collect();
    let functions = module.functions.iter_mut().map(|(_, f)| f);
    for function in functions.chain(module.entry_points.iter_mut().map(|e| &mut e.function)) {
        let body = std::mem::take(&mut function.body);
        function.body = fix_block(body, function, &pointer_parameters);
    }
}

/// `block` with its calls (and those of the blocks inside it) fixed.
fn fix_block(
    block: Block,
    function: &mut Function,
    pointer_parameters: &HashMap<Handle<Function>, Vec<Option<Handle<Type>>>>,
) -> Block {
    let mut out = Block::with_capacity(block.len());
    let fix = |b: Block, function: &mut Function| fix_block(b, function, pointer_parameters);
    for (statement, span) in block.span_into_iter() {
        let statement = match statement {
            Statement::Call { function: callee, mut arguments, result } => {
                let mut after = Vec::new();
                let pointees = pointer_parameters.get(&callee).map_or(&[][..], Vec::as_slice);
                for (k, argument) in arguments.iter_mut().enumerate() {
                    let Some(Some(pointee)) = pointees.get(k) else { continue };
                    let chain = *argument;
                    if !matches!(
                        function.expressions[chain],
                        Expression::Access { .. } | Expression::AccessIndex { .. }
                    ) {
                        continue;
                    }
                    let (temporary, back) = copy_through_temporary(function, chain, *pointee, span, &mut out);
                    *argument = temporary;
                    after.push(back);
                }
                out.push(Statement::Call { function: callee, arguments, result }, span);
                for statements in after {
                    for s in statements {
                        out.push(s, span);
                    }
                }
                continue;
            }
            Statement::Block(inner) => Statement::Block(fix(inner, function)),
            Statement::If { condition, accept, reject } => {
                Statement::If { condition, accept: fix(accept, function), reject: fix(reject, function) }
            }
            Statement::Loop { body, continuing, break_if } => {
                Statement::Loop { body: fix(body, function), continuing: fix(continuing, function), break_if }
            }
            Statement::Switch { selector, mut cases } => {
                for case in &mut cases {
                    case.body = fix(std::mem::take(&mut case.body), function);
                }
                Statement::Switch { selector, cases }
            }
            other => other,
        };
        out.push(statement, span);
    }
    out
}

/// A temporary local of type `pointee` holding what `chain` points at: the statements
/// that fill it are pushed to `out`; returns the temporary's pointer and the statements
/// that copy it back into `chain` after the call.
fn copy_through_temporary(
    function: &mut Function,
    chain: Handle<Expression>,
    pointee: Handle<Type>,
    span: Span,
    out: &mut Block,
) -> (Handle<Expression>, Vec<Statement>) {
    let locals: &mut Arena<LocalVariable> = &mut function.local_variables;
    let name = format!("rs_argument{}", locals.len());
    let local = locals.append(LocalVariable { name: Some(name), ty: pointee, init: None }, span);
    let expressions = &mut function.expressions;
    // A local's pointer needs no emitting; loads do.
    let temporary = expressions.append(Expression::LocalVariable(local), span);
    let copy_in = expressions.append(Expression::Load { pointer: chain }, span);
    out.push(Statement::Emit(naga::Range::new_from_bounds(copy_in, copy_in)), span);
    out.push(Statement::Store { pointer: temporary, value: copy_in }, span);
    let copy_out = expressions.append(Expression::Load { pointer: temporary }, span);
    let back = vec![
        Statement::Emit(naga::Range::new_from_bounds(copy_out, copy_out)),
        Statement::Store { pointer: chain, value: copy_out },
    ];
    (temporary, back)
}
