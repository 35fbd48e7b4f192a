//! The ray inspector's tree as text: one block a ray, one line a quantity, the GPU's f32
//! value beside f64's, a `*` where they differ by more than the threshold, and a line
//! under the first ray on which they disagree about what is hit.

use std::fmt::Write as _;

use super::{Inspection, RayValues};
use crate::reference::inspect_log::RayKind;

/// A number as the table prints it: 10 significant digits, enough to see f32's last one;
/// in scientific notation when it is tiny or huge; the tracer's NO_HIT as "no hit".
fn number(x: f64) -> String {
    if x.abs() >= 1e30 {
        return "no hit".to_string();
    }
    if x != 0.0 && !(1e-3..1e7).contains(&x.abs()) {
        return format!("{x:.8e}");
    }
    format!("{x:.9e}").parse::<f64>().map_or_else(|_| x.to_string(), |v| format!("{v}"))
}

fn values(v: &[f64]) -> String {
    match v {
        [x] => number(*x),
        _ => format!("({})", v.iter().map(|x| number(*x)).collect::<Vec<_>>().join(", ")),
    }
}

fn kind_name(kind: RayKind) -> &'static str {
    match kind {
        RayKind::Camera => "camera",
        RayKind::Reflected => "reflected",
        RayKind::Refracted => "refracted",
        RayKind::Shadow => "shadow",
    }
}

fn heading(k: usize, ray: &RayValues) -> String {
    let from = ray.parent.map_or(String::new(), |p| format!(" from ray {p}"));
    format!("ray {k}: {} ray{from}, depth {}", kind_name(ray.kind), ray.depth)
}

/// The whole tree.
pub fn inspection_text(inspection: &Inspection) -> String {
    let mut out = String::new();
    let [x, y] = inspection.pixel;
    let [w, h] = inspection.resolution;
    let _ = writeln!(
        out,
        "pixel {x},{y} of {w}x{h}: the GPU's f32 values, then f64's (* differs by more than {:e} relative)",
        inspection.threshold
    );
    let _ = writeln!(
        out,
        "  film position   {}   {}",
        values(&inspection.film_gpu),
        values(&inspection.film_f64)
    );
    let _ = writeln!(
        out,
        "  colour          {}   {}",
        values(&inspection.color_gpu),
        values(&inspection.color_f64)
    );
    for k in 0..inspection.gpu.len().max(inspection.f64.len()) {
        let (gpu, reference) = (inspection.gpu.get(k), inspection.f64.get(k));
        let _ = writeln!(out);
        let _ = writeln!(out, "{}", heading(k, gpu.or(reference).expect("one of them has ray k")));
        let differing = inspection.differing(k);
        let hit = |r: Option<&RayValues>| r.map_or("(none)".to_string(), |r| r.hit.clone());
        let _ = writeln!(out, "  {:<17}{}   {}", "hit", hit(gpu), hit(reference));
        let theirs = reference.map(RayValues::quantities).unwrap_or_default();
        for (name, mine) in gpu.map(RayValues::quantities).unwrap_or_default() {
            let other = theirs.iter().find(|(n, _)| *n == name).map_or("—".to_string(), |(_, v)| values(v));
            let mark = if differing.contains(&name) { "*" } else { " " };
            let _ = writeln!(out, "{mark} {name:<17}{}   {other}", values(&mine));
        }
        if let Some(search) = gpu.and_then(|r| r.implicit) {
            let _ = writeln!(
                out,
                "  {:<17}{} evaluations, last interval {}   —",
                "root finder",
                search.steps,
                values(&search.interval)
            );
        }
        if let (Some(a), Some(b)) = (gpu, reference) {
            let _ = writeln!(
                out,
                "  {:<17}{} boxes, {} primitives   {} boxes, {} primitives",
                "tests", a.box_tests, a.primitive_tests, b.box_tests, b.primitive_tests
            );
        }
        if k == 0 {
            let f32_cpu = &inspection.f32_cpu;
            let hit = if f32_cpu.hit { "a hit" } else { "a miss" };
            let _ = writeln!(
                out,
                "  {:<17}{hit}, t {}, direction {}",
                "f32 CPU mode",
                number(f32_cpu.t),
                values(&f32_cpu.direction)
            );
        }
        if inspection.first_disagreement == Some(k) {
            let _ = writeln!(out, "  ^ the first ray where the GPU and f64 disagree on what is hit");
        }
    }
    if inspection.dropped > 0 {
        let _ = writeln!(out, "\n{} more rays on the GPU did not fit its log", inspection.dropped);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn numbers_keep_ten_figures_and_switch_to_exponents_at_the_ends() {
        assert_eq!(number(6.156120619123), "6.156120619");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(4.52213873e-25), "4.52213873e-25");
        assert_eq!(number(-0.00004699826241), "-4.69982624e-5");
        assert_eq!(number(3.0e38), "no hit");
    }
}
