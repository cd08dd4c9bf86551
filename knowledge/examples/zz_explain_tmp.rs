use geosem_knowledge::Knowledge;
use oxigraph::sparql::{QueryResults, SparqlEvaluator};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mut k = Knowledge::embedded().unwrap();
    let mut targets: Vec<String> = k.object_classes().unwrap().into_iter().collect();
    targets.sort();
    let zones = ["Kitchen", "LivingRoom", "Office", "Bedroom"];
    let mut x: u64 = 7;
    let mut next = |m: usize| { x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); (x >> 33) as usize % m };
    let n: usize = a[3].parse().unwrap();
    for _ in 0..n {
        let objects: Vec<(String, f32)> = (0..5).map(|_| (targets[next(targets.len())].clone(), 0.5 + next(50) as f32 / 100.0)).collect();
        k.update_relations(&objects, Some(zones[next(zones.len())])).unwrap();
    }
    let text = std::fs::read_to_string(&a[1]).unwrap().replace("?target", &format!("<https://geosem.dev/ontology#{}>", a[2]));
    if a.len() > 4 {
        let q = geosem_knowledge::QueryFile::load(std::path::Path::new(&a[1])).unwrap();
        let mut best = std::time::Duration::MAX; let mut c = 0;
        for _ in 0..15 { let t = std::time::Instant::now();
            c = q.run(&k, &[("target", &a[2])]).unwrap().len();
            best = best.min(t.elapsed()); }
        eprintln!("{}: {c} rows, best {:?}", a[1], best);
        return;
    }
    let t = std::time::Instant::now();
    let (r, e) = SparqlEvaluator::new().parse_query(&text).unwrap().on_store(k.store()).compute_statistics().explain();
    let mut c = 0; if let Ok(QueryResults::Solutions(s)) = r { for _ in s { c += 1; } }
    eprintln!("{c} rows in {:?}", t.elapsed());
    let mut buf = Vec::new(); e.write_in_json(&mut buf).unwrap();
    println!("{}", String::from_utf8(buf).unwrap());
}
