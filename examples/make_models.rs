//! Writes the example models (`examples/models/`), which raysandbox generates rather
//! than ships from elsewhere: `cargo run --example make_models`.

fn main() -> std::io::Result<()> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models");
    std::fs::create_dir_all(&dir)?;
    let (segments, sides) = raysandbox::fixtures::TORUS_KNOT_SIZE;
    std::fs::write(dir.join("knot.obj"), raysandbox::fixtures::torus_knot_obj(segments, sides))?;
    std::fs::write(dir.join("knot.mtl"), raysandbox::fixtures::TORUS_KNOT_MTL)?;
    eprintln!("wrote knot.obj and knot.mtl to {}", dir.display());
    Ok(())
}
