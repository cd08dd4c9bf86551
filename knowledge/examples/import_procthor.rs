//! The library side of `geosem knowledge import-procthor`, runnable without
//! building the whole `geosem` binary:
//! `cargo run -p geosem-knowledge --example import_procthor -- DIR FILE`.
//! The output is byte-identical to the CLI's for the same arguments.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(dir), Some(out)) = (args.next(), args.next()) else {
        return Err("usage: import_procthor DIR FILE".into());
    };
    let command = format!("geosem knowledge import-procthor --from {dir} -o {out}");
    let ttl = geosem_knowledge::procthor::import_turtle(std::path::Path::new(&dir), &command)?;
    std::fs::write(&out, ttl)?;
    eprintln!("wrote {out}");
    Ok(())
}
