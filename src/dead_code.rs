//! Removing from a naga module the code that its override constants switch off, before
//! wgpu and the driver see it. naga's `process_overrides` turns each override into a
//! constant but keeps `if HAS_TORI && …` and its body; lavapipe inlines every function
//! such a body calls before it finds the branch dead, and that is most of a pipeline's
//! build (docs/benchmarks.md, "Start-up": the spheres-only tracer built in 2.2 s with
//! the shapes' code in dead branches, 0.57 s without it). Here an `if` whose condition
//! is constant becomes the block it takes, and functions no longer called go.

use std::collections::HashMap;

use naga::{
    BinaryOperator, Block, Expression, Function, Handle, Literal, LocalVariable, Module, Statement,
    UnaryOperator,
};

/// Local booleans known to hold one constant wherever they are read.
type Known = HashMap<Handle<LocalVariable>, bool>;

/// `module` with `constants` applied to its overrides, every `if` on a constant
/// condition replaced by the block it takes, and what is no longer used removed;
/// validated. The result has no overrides: build its pipeline without constants.
pub fn specialised(
    module: &Module,
    constants: &[(&str, f64)],
) -> Result<(Module, naga::valid::ModuleInfo), String> {
    let validate = |module: &Module| {
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(module)
            .map_err(|e| {
                let mut message = e.as_inner().to_string();
                let mut source = std::error::Error::source(e.as_inner());
                while let Some(cause) = source {
                    message.push_str(&format!(": {cause}"));
                    source = cause.source();
                }
                message
            })
    };
    let info = validate(module)?;
    let constants: naga::back::PipelineConstants =
        constants.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let (processed, _) = naga::back::pipeline_constants::process_overrides(module, &info, None, &constants)
        .map_err(|e| format!("pipeline constants: {e}"))?;
    let mut module = processed.into_owned();
    let results: Results =
        module.functions.iter().filter_map(|(h, f)| f.result.as_ref().map(|r| (h, r.ty))).collect();
    let mut functions = std::mem::take(&mut module.functions);
    for (_, function) in functions.iter_mut() {
        prune_function(&module, &results, function);
    }
    module.functions = functions;
    let mut entry_points = std::mem::take(&mut module.entry_points);
    for entry in &mut entry_points {
        prune_function(&module, &results, &mut entry.function);
    }
    module.entry_points = entry_points;
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    let info = validate(&module)?;
    Ok((module, info))
}

/// Prunes until nothing changes: WGSL's `a && b` reaches naga as a local boolean set
/// in an `if` on `a`, then read, so a branch pruned can make a local constant and the
/// `if` that reads it prunable in turn.
fn prune_function(module: &Module, results: &Results, function: &mut Function) {
    let mut known = Known::new();
    for _ in 0..8 {
        let body = std::mem::take(&mut function.body);
        function.body = pruned(module, function, &known, body);
        let now = constant_locals(module, function, &known);
        if now == known {
            break;
        }
        known = now;
    }
    orphans_to_zero(function, results);
}

/// Each function's result type.
type Results = HashMap<Handle<Function>, Handle<naga::Type>>;

/// A call's or an atomic's result whose statement went with a pruned branch is nothing's
/// now; naga wants each produced by its statement, so it becomes a zero of its type
/// (which needs no statement), and the function it named can go.
fn orphans_to_zero(function: &mut Function, results: &Results) {
    let mut produced = std::collections::HashSet::new();
    collect_results(&function.body, &mut produced);
    for (handle, expression) in function.expressions.iter_mut() {
        let ty = match *expression {
            Expression::CallResult(f) => results.get(&f).copied(),
            Expression::AtomicResult { ty, .. } => Some(ty),
            _ => continue,
        };
        if let Some(ty) = ty.filter(|_| !produced.contains(&handle)) {
            *expression = Expression::ZeroValue(ty);
        }
    }
}

/// The call and atomic results that `block`'s statements produce.
fn collect_results(block: &Block, produced: &mut std::collections::HashSet<Handle<Expression>>) {
    for statement in block.iter() {
        match statement {
            Statement::Call { result: Some(r), .. } | Statement::Atomic { result: Some(r), .. } => {
                produced.insert(*r);
            }
            Statement::Block(inner) => collect_results(inner, produced),
            Statement::If { accept, reject, .. } => {
                collect_results(accept, produced);
                collect_results(reject, produced);
            }
            Statement::Loop { body, continuing, .. } => {
                collect_results(body, produced);
                collect_results(continuing, produced);
            }
            Statement::Switch { cases, .. } => {
                for case in cases {
                    collect_results(&case.body, produced);
                }
            }
            _ => {}
        }
    }
}

/// The local booleans with no initializer that are stored exactly once, a constant,
/// before any read in the order of the statements, and used only by loads and that
/// store.
fn constant_locals(module: &Module, function: &Function, known: &Known) -> Known {
    let local_of = |pointer: Handle<Expression>| match function.expressions[pointer] {
        Expression::LocalVariable(l) => Some(l),
        _ => None,
    };
    // Locals whose pointer is used by anything but a load or a store are out.
    let mut excluded: std::collections::HashSet<Handle<LocalVariable>> = Default::default();
    for (_, expression) in function.expressions.iter() {
        if let Expression::Access { base, .. } | Expression::AccessIndex { base, .. } = *expression {
            excluded.extend(local_of(base));
        }
    }
    let mut stores: HashMap<Handle<LocalVariable>, (usize, Option<bool>)> = HashMap::new();
    let mut read_before_store: std::collections::HashSet<Handle<LocalVariable>> = Default::default();
    let mut walk = Walk {
        module,
        function,
        known,
        local_of: &local_of,
        stores: &mut stores,
        read_before_store: &mut read_before_store,
        excluded: &mut excluded,
    };
    walk.block(&function.body);
    stores
        .into_iter()
        .filter(|(l, (count, _))| {
            *count == 1
                && function.local_variables[*l].init.is_none()
                && !excluded.contains(l)
                && !read_before_store.contains(l)
        })
        .filter_map(|(l, (_, value))| value.map(|b| (l, b)))
        .collect()
}

/// The statements in order, for [`constant_locals`].
struct Walk<'a, F: Fn(Handle<Expression>) -> Option<Handle<LocalVariable>>> {
    module: &'a Module,
    function: &'a Function,
    known: &'a Known,
    local_of: &'a F,
    stores: &'a mut HashMap<Handle<LocalVariable>, (usize, Option<bool>)>,
    read_before_store: &'a mut std::collections::HashSet<Handle<LocalVariable>>,
    excluded: &'a mut std::collections::HashSet<Handle<LocalVariable>>,
}

impl<F: Fn(Handle<Expression>) -> Option<Handle<LocalVariable>>> Walk<'_, F> {
    fn block(&mut self, block: &Block) {
        for statement in block.iter() {
            match statement {
                Statement::Emit(range) => {
                    for e in range.clone() {
                        if let Expression::Load { pointer } = self.function.expressions[e]
                            && let Some(l) = (self.local_of)(pointer)
                            && !self.stores.contains_key(&l)
                        {
                            self.read_before_store.insert(l);
                        }
                    }
                }
                Statement::Store { pointer, value } => {
                    if let Some(l) = (self.local_of)(*pointer) {
                        let value = constant_bool(self.module, self.function, self.known, *value);
                        let entry = self.stores.entry(l).or_insert((0, value));
                        entry.0 += 1;
                    }
                }
                Statement::Call { arguments, .. } => {
                    self.excluded.extend(arguments.iter().filter_map(|a| (self.local_of)(*a)));
                }
                Statement::Block(inner) => self.block(inner),
                Statement::If { accept, reject, .. } => {
                    self.block(accept);
                    self.block(reject);
                }
                Statement::Loop { body, continuing, .. } => {
                    self.block(body);
                    self.block(continuing);
                }
                Statement::Switch { cases, .. } => {
                    for case in cases {
                        self.block(&case.body);
                    }
                }
                _ => {}
            }
        }
    }
}

/// `block` with each `if` on a constant condition replaced by the block it takes, in
/// nested blocks, loops and switches too.
fn pruned(module: &Module, function: &Function, known: &Known, block: Block) -> Block {
    let mut out = Block::with_capacity(block.len());
    for (statement, span) in block.span_into_iter() {
        let statement = match statement {
            Statement::If { condition, accept, reject } => {
                match constant_bool(module, function, known, condition) {
                    Some(taken) => {
                        Statement::Block(pruned(module, function, known, if taken { accept } else { reject }))
                    }
                    None => Statement::If {
                        condition,
                        accept: pruned(module, function, known, accept),
                        reject: pruned(module, function, known, reject),
                    },
                }
            }
            Statement::Block(inner) => Statement::Block(pruned(module, function, known, inner)),
            Statement::Loop { body, continuing, break_if } => Statement::Loop {
                body: pruned(module, function, known, body),
                continuing: pruned(module, function, known, continuing),
                break_if,
            },
            Statement::Switch { selector, cases } => Statement::Switch {
                selector,
                cases: cases
                    .into_iter()
                    .map(|case| naga::SwitchCase { body: pruned(module, function, known, case.body), ..case })
                    .collect(),
            },
            other => other,
        };
        let ends = diverges(&statement);
        out.push(statement, span);
        if ends {
            // What follows a break, continue or return in the same block never runs
            // (a loop that a constant bound ends at once keeps only its `break`).
            break;
        }
    }
    out
}

/// Whether control never passes `statement` to the one after it. (Not `discard`: in
/// WGSL it demotes the invocation to a helper, which goes on for its neighbours'
/// derivatives.)
fn diverges(statement: &Statement) -> bool {
    match statement {
        Statement::Break | Statement::Continue | Statement::Return { .. } => true,
        Statement::Block(inner) => inner.last().is_some_and(diverges),
        _ => false,
    }
}

/// The value of a `u32` expression made of constants: a literal, a constant, and
/// `select` on a constant condition.
fn constant_u32(
    module: &Module,
    function: &Function,
    known: &Known,
    expression: Handle<Expression>,
) -> Option<u32> {
    match function.expressions[expression] {
        Expression::Literal(Literal::U32(v)) => Some(v),
        Expression::Constant(c) => match module.global_expressions[module.constants[c].init] {
            Expression::Literal(Literal::U32(v)) => Some(v),
            _ => None,
        },
        Expression::Select { condition, accept, reject } => {
            let taken = if constant_bool(module, function, known, condition)? { accept } else { reject };
            constant_u32(module, function, known, taken)
        }
        _ => None,
    }
}

/// The value of a boolean expression that does not depend on anything but constants:
/// a literal, a constant, a load of a `known` local, `!`, `&&` or `||` where one side
/// decides (so `false && x` is false whatever `x` is), and `<` on `u32`s where the
/// right side is a constant 0 or both are constants.
fn constant_bool(
    module: &Module,
    function: &Function,
    known: &Known,
    expression: Handle<Expression>,
) -> Option<bool> {
    let value = |e| constant_bool(module, function, known, e);
    match function.expressions[expression] {
        Expression::Load { pointer } => match function.expressions[pointer] {
            Expression::LocalVariable(l) => known.get(&l).copied(),
            _ => None,
        },
        Expression::Literal(Literal::Bool(b)) => Some(b),
        Expression::Constant(c) => match module.global_expressions[module.constants[c].init] {
            Expression::Literal(Literal::Bool(b)) => Some(b),
            _ => None,
        },
        Expression::Unary { op: UnaryOperator::LogicalNot, expr } => value(expr).map(|b| !b),
        // A loop over `select(0u, count, HAS_X)` things with HAS_X false: `i < 0u`.
        Expression::Binary { op: BinaryOperator::Less, left, right } => {
            let number = |e| constant_u32(module, function, known, e);
            match (number(left), number(right)) {
                (Some(a), Some(b)) => Some(a < b),
                (_, Some(0)) => Some(false),
                _ => None,
            }
        }
        Expression::Binary { op: BinaryOperator::LogicalAnd, left, right } => {
            match (value(left), value(right)) {
                (Some(false), _) | (_, Some(false)) => Some(false),
                (Some(true), Some(true)) => Some(true),
                _ => None,
            }
        }
        Expression::Binary { op: BinaryOperator::LogicalOr, left, right } => {
            match (value(left), value(right)) {
                (Some(true), _) | (_, Some(true)) => Some(true),
                (Some(false), Some(false)) => Some(false),
                _ => None,
            }
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "
override FAST: bool = true;
override DEPTH: u32 = 2u;
fn expensive(x: f32) -> f32 { return sqrt(x) * 2.0; }
fn cheap(x: f32) -> f32 { return x; }
fn looped(x: f32) -> f32 { return x * 0.5; }
@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    var v = p.x;
    if !FAST && p.y > 0.0 {
        v = expensive(v);
    } else {
        v = cheap(v);
    }
    if DEPTH > 3u || FAST { v += 1.0; }
    let count = select(0u, u32(p.y), !FAST);
    for (var i = 0u; i < count; i += 1u) {
        v = looped(v);
    }
    return vec4<f32>(v);
}";

    fn module() -> Module {
        naga::front::wgsl::parse_str(SOURCE).unwrap()
    }

    fn names(module: &Module) -> Vec<String> {
        module.functions.iter().filter_map(|(_, f)| f.name.clone()).collect()
    }

    /// With FAST, `!FAST && …` is false whatever the pixel, so `expensive` is never
    /// called and goes, and so does `looped`, in a loop over `select(0u, …, !FAST)`
    /// things; without FAST, both depend on the pixel and stay.
    #[test]
    fn a_branch_the_constants_switch_off_goes_with_what_only_it_calls() {
        let (fast, _) = specialised(&module(), &[("FAST", 1.0)]).unwrap();
        assert_eq!(names(&fast), ["cheap"]);
        assert!(fast.overrides.is_empty(), "the overrides became constants");
        let (slow, _) = specialised(&module(), &[("FAST", 0.0)]).unwrap();
        assert_eq!(names(&slow), ["expensive", "cheap", "looped"]);
    }

    /// After an `if` on a true constant that returns, the rest of the function never
    /// runs: what only it calls goes.
    #[test]
    fn code_after_a_return_that_always_happens_goes() {
        let source = "
override EARLY: bool = true;
fn late(x: f32) -> f32 { return x * 3.0; }
fn shade(x: f32) -> f32 {
    if EARLY { return x; }
    return late(x);
}
@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> { return vec4<f32>(shade(p.x)); }";
        let module = naga::front::wgsl::parse_str(source).unwrap();
        let (early, _) = specialised(&module, &[]).unwrap();
        assert_eq!(names(&early), ["shade"]);
        let (late, _) = specialised(&module, &[("EARLY", 0.0)]).unwrap();
        assert_eq!(names(&late), ["late", "shade"]);
    }

    #[test]
    fn the_pruned_module_writes_spir_v() {
        let (module, info) = specialised(&module(), &[("FAST", 1.0), ("DEPTH", 5.0)]).unwrap();
        let options = naga::back::spv::Options::default();
        let pipeline = naga::back::spv::PipelineOptions {
            shader_stage: naga::ShaderStage::Fragment,
            entry_point: "fs_main".into(),
        };
        assert!(naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline)).is_ok());
    }
}
