//! Soak: many instantiate / initialize / step / free cycles with flat resident memory, and a
//! long run without drift of the mean contact force. The committed test runs 1 000 cycles;
//! `scripts/soak` runs the ignored ones (10 000 cycles, a simulated hour) and prints the figures.
mod common_driver;
use common_driver::*;
use contactline::fmu::oscillator::Oscillator;
use contactline::fmu::catenary::{vr as c, Catenary};
use contactline::fmu::pantograph::{vr as p, Pantograph};

/// `n` cycles of: a Pantograph–Catenary pair (small test catenary) and an Oscillator,
/// instantiated, initialized, stepped 20 × 1 ms (with a state saved and restored), freed.
/// Returns (RSS after the first 10 % of cycles, peak RSS, RSS at the end), bytes.
fn cycles(n: usize) -> (u64, u64, u64) {
    let mut warm = 0;
    let mut peak = 0;
    for k in 0..n {
        let mut pan = Fmu::<Pantograph>::new();
        let mut cat = Fmu::<Catenary>::new();
        cat.set_string(c::CATENARY_FILE, &small_catenary());
        pan.init();
        cat.init();
        let f = cosim(&mut pan, &mut cat, 20, 1e-3, |_, _| {});
        assert!(f.iter().all(|x| x.is_finite()));
        let mut osc = Fmu::<Oscillator>::new();
        osc.init();
        for _ in 0..20 {
            osc.step(1e-3);
        }
        drop((pan, cat, osc));
        if k + 1 == (n / 10).max(1) {
            warm = rss_bytes();
        }
        if k % 50 == 0 || k + 1 == n {
            peak = peak.max(rss_bytes());
        }
    }
    (warm, peak, rss_bytes())
}

fn mib(b: u64) -> f64 {
    b as f64 / (1024.0 * 1024.0)
}

fn soak(n: usize, allowed_growth_mib: f64) {
    let start = rss_bytes();
    let (warm, peak, end) = cycles(n);
    eprintln!(
        "soak: {n} cycles (Pantograph + Catenary pair and an Oscillator, 20 steps each): RSS {:.1} MiB at start, {:.1} MiB after {} cycles, {:.1} MiB at the end, peak {:.1} MiB; growth after warm-up {:+.2} MiB",
        mib(start),
        mib(warm),
        (n / 10).max(1),
        mib(end),
        mib(peak),
        mib(end) - mib(warm)
    );
    assert!(mib(end) - mib(warm) < allowed_growth_mib, "resident memory grew by {:.1} MiB", mib(end) - mib(warm));
}

#[test]
fn thousand_cycles_with_flat_memory() {
    soak(1000, 8.0);
}

#[test]
#[ignore = "long: run by scripts/soak"]
fn ten_thousand_cycles_with_flat_memory() {
    soak(10_000, 8.0);
}

/// The benchmark catenary with the pantograph driven back and forth over spans 3–8 at 300 km/h
/// (position input) for a simulated hour (CONTACTLINE_SOAK_SECONDS to change it): the mean and σ
/// of the contact force per pass must not drift.
#[test]
#[ignore = "long (about 2-3 minutes): run by scripts/soak"]
fn simulated_hour_without_drift() {
    let seconds: f64 = std::env::var("CONTACTLINE_SOAK_SECONDS").ok().and_then(|v| v.parse().ok()).unwrap_or(3600.0);
    let h = 1e-3;
    let steps = (seconds / h).round() as usize;
    let (a, b, v) = (110.0, 440.0, 300.0 / 3.6);
    let pos = |t: f64| {
        let period = 2.0 * (b - a) / v;
        let u = (t / period).fract() * period * v;
        if u <= b - a { a + u } else { b - (u - (b - a)) }
    };
    let mut pan = Fmu::<Pantograph>::new();
    let mut cat = Fmu::<Catenary>::new();
    cat.set_bool(c::USE_POSITION_INPUT, true);
    cat.set_real(c::PANTOGRAPH_POSITION_M, pos(0.0));
    pan.set_real(p::UPLIFT_N, 157.3);
    pan.init();
    cat.init();
    let t0 = std::time::Instant::now();
    let f = cosim(&mut pan, &mut cat, steps, h, |i, cat| cat.set_real(c::PANTOGRAPH_POSITION_M, pos((i + 1) as f64 * h)));
    let wall = t0.elapsed().as_secs_f64();
    // one period: there and back (the two directions differ a little)
    let per_pass = (2.0 * (b - a) / v / h).round() as usize;
    let passes: Vec<(f64, f64)> = f
        .chunks_exact(per_pass)
        .map(|w| {
            let m = w.iter().sum::<f64>() / w.len() as f64;
            let s = (w.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / w.len() as f64).sqrt();
            (m, s)
        })
        .collect();
    let k = (passes.len() / 10).max(1);
    let avg = |p: &[(f64, f64)]| (p.iter().map(|x| x.0).sum::<f64>() / p.len() as f64, p.iter().map(|x| x.1).sum::<f64>() / p.len() as f64);
    let (m0, s0) = avg(&passes[1..=k]);
    let (m1, s1) = avg(&passes[passes.len() - k..]);
    let drift = (m1 - m0) / m0;
    eprintln!(
        "simulated {seconds} s ({steps} steps, {} periods there and back of {per_pass} steps) in {wall:.0} s: mean contact force {m0:.4} N over periods 2-{}, {m1:.4} N over the last {k} (drift {:+.2e}); σ {s0:.3} N vs {s1:.3} N; max |F| {:.1} N; RSS {:.0} MiB",
        passes.len(),
        k + 1,
        drift,
        f.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        mib(rss_bytes())
    );
    assert!(drift.abs() < 1e-3, "mean contact force drifted by {drift:e}");
    // σ over a group of periods scatters by a few per cent (the turnarounds meet the waves of
    // earlier passes differently); a drift would be far larger
    assert!(((s1 - s0) / s0).abs() < 5e-2, "σ drifted: {s0} → {s1}");
}
