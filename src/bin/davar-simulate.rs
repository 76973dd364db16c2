//! Writes a simulated rate recording (one sample a line) for the bundled examples and for tests.
//!
//! `davar-simulate <x1|x2|x3|fog> <seed> <output file>`: the three signals of Wang et al. (2016), in °/h at
//! τ0 = 0.01 s, or the bundled FOG recording (400 Hz, three gyros, time column, vibration and lost telemetry).

use std::io::Write;

use davar::simulate;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Err(message) = run(&args) {
        eprintln!(
            "davar-simulate: {message}\nusage: davar-simulate <x1|x2|x3|fog> <seed> <output file>"
        );
        std::process::exit(2);
    }
}

fn run(args: &[String]) -> Result<(), String> {
    let [_, signal, seed, out] = args else {
        return Err("expected three arguments".into());
    };
    let seed: u64 = seed
        .parse()
        .map_err(|_| format!("seed \"{seed}\" is not a non-negative integer"))?;
    if signal == "fog" {
        return std::fs::write(out, davar::simulate::fog_example_csv(seed))
            .map_err(|e| format!("cannot write {out}: {e}"));
    }
    let (description, rate) = match signal.as_str() {
        "x1" => (
            "x1: white noise, sigma 1 deg/h, 6000 samples",
            simulate::paper_x1(seed),
        ),
        "x2" => (
            "x2: white noise, sigma growing linearly from 1 to 10 deg/h, 600000 samples",
            simulate::white_growing(600_000, 1.0, 10.0, seed),
        ),
        "x3" => (
            "x3: white noise, sigma 1 deg/h, 60000 samples, data lost at 200-220 s and 400-500 s",
            simulate::with_gaps(
                simulate::white(60_000, 1.0, seed),
                0.01,
                &[(200.0, 220.0), (400.0, 500.0)],
            ),
        ),
        other => return Err(format!("unknown signal \"{other}\"")),
    };
    let file = std::fs::File::create(out).map_err(|e| format!("cannot create {out}: {e}"))?;
    let mut w = std::io::BufWriter::new(file);
    let write = |w: &mut std::io::BufWriter<std::fs::File>| -> std::io::Result<()> {
        writeln!(
            w,
            "# davar example {description}; tau0 = 0.01 s; seed {seed}; NaN = lost data"
        )?;
        writeln!(w, "rate_deg_h")?;
        for x in &rate {
            writeln!(w, "{x}")?;
        }
        w.flush()
    };
    write(&mut w).map_err(|e| format!("cannot write {out}: {e}"))
}
