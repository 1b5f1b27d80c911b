//! Every variant of the vector kernels gives the same bits: the default run (modal catenary,
//! screened dropper checks, the multibody pantograph) stepped with the kernels capped at each
//! instruction-set level this CPU has — the portable loops, AVX2, AVX-512 — gives the same
//! contact force series and end state to the last bit. On an AVX-512 host this is what runs the
//! AVX2 kernels at all (the dispatch takes the widest).
use contactline::catenary::modal::simd::{capped, detected, Level};
use contactline::catenary::{CatenaryModel, CatenarySpec, ModalModel};
use contactline::sim::{run, Record, RunOptions, Scenario};
use std::sync::Arc;

#[test]
fn every_kernel_level_gives_the_same_run() {
    let model: Arc<dyn CatenaryModel> = Arc::new(ModalModel::new(&CatenarySpec::benchmark()).unwrap());
    let s = Scenario::default();
    let levels: Vec<Level> = Level::ALL.into_iter().filter(|&l| l <= detected()).collect();
    let runs: Vec<(Level, Vec<u64>)> = levels
        .iter()
        .map(|&l| {
            let r = capped(l, || run(&s, RunOptions { model: Some(model.clone()), record: Record::All, ..Default::default() }).unwrap());
            let mut bits: Vec<u64> = r.series.total_force_n.iter().chain(&r.series.wire_height_m).map(|x| x.to_bits()).collect();
            bits.push(r.stats.std_n.to_bits());
            (l, bits)
        })
        .collect();
    assert!(runs[0].1.len() > 10_000);
    for (l, bits) in &runs[1..] {
        let first = bits.iter().zip(&runs[0].1).position(|(a, b)| a != b);
        assert!(first.is_none(), "{l:?} differs from {:?} first at sample {first:?}", runs[0].0);
    }
    eprintln!("levels compared: {levels:?}");
}
