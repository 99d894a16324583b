//! Prints what the reader makes of STEP files (a development aid).
fn main() {
    for p in std::env::args().skip(1) {
        let t = std::time::Instant::now();
        match cellctl_step_sys::read(std::path::Path::new(&p)) {
            Ok(a) => {
                println!(
                    "{p}: unit {} m, {} nodes, {:?}",
                    a.unit_m,
                    a.nodes.len(),
                    t.elapsed()
                );
                for n in &a.nodes {
                    let t = [n.placement[0][3], n.placement[1][3], n.placement[2][3]];
                    println!(
                        "  {:<50} product {:<20} group {} parent {:?} t {:?} bounds {:?} tris {}",
                        n.path,
                        n.product,
                        n.group,
                        n.parent,
                        t,
                        n.bounds,
                        n.triangles.len()
                    );
                }
            }
            Err(e) => println!("{p}: ERROR {e}"),
        }
    }
}
