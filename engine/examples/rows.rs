fn main() {
    let t = std::env::args().nth(1).unwrap_or("Cup".into());
    let k = geosem_engine::Knowledge::embedded().unwrap();
    let q = geosem_engine::QuerySet::embedded().unwrap();
    for qf in q.queries() {
        let s = std::time::Instant::now();
        let rows = qf.run(&k, &[("target", &t)]).unwrap();
        println!("{}: {} rows in {:?}", qf.name, rows.len(), s.elapsed());
    }
}
