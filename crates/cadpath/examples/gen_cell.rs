//! Writes a generated cell file (`cadpath::generate`): `cargo run -p cadpath --example gen_cell --
//! N [--wall] > cell.toml`, then `cellctl plan cell.toml -o OUT.JBI --json`.

fn main() {
    let mut args = std::env::args().skip(1);
    let parts = match args.next().map(|a| a.parse::<usize>()) {
        Some(Ok(n)) => n,
        _ => {
            eprintln!("usage: gen_cell N [--wall]");
            std::process::exit(2);
        }
    };
    let wall = args.any(|a| a == "--wall");
    let spec = cadpath::generate::GridCell { parts, wall }.spec();
    match toml::to_string(&spec) {
        Ok(text) => print!("{text}"),
        Err(e) => {
            eprintln!("gen_cell: {e}");
            std::process::exit(1);
        }
    }
}
