//! The DSACON32m imperfection model (`tactile::ImperfectSensor`) against hand-computed
//! values: a known gain map, crosstalk of one loaded cell, a held step load against the
//! first-order closed form, latency counted in frames, drops, dead and stuck cells; bad
//! values are refused with the key and the line (exit 2); the simulator applies them,
//! deterministically, and the real-hand backend says it ignores them.

use sdh2_testbed::tactile::{
    CELLS_PER_FRAME, CELLS_X, ImperfectSensor, ImperfectionOptions, Matrix, MatrixLayout,
    TactileFrame,
};

mod support;

use support::cli::{root, sdh2, text};

const PERIOD_S: f64 = 1.0 / 30.0;

fn sensor(o: ImperfectionOptions) -> ImperfectSensor {
    assert_eq!(o.validate(), Ok(()));
    ImperfectSensor::new(o, 11, PERIOD_S)
}

fn cell(m: &MatrixLayout, row: usize, col: usize) -> usize {
    m.offset + row * CELLS_X + col
}

#[test]
fn no_imperfection_changes_nothing() {
    let mut s = sensor(ImperfectionOptions::default());
    let mut counts: Vec<f64> = (0..CELLS_PER_FRAME).map(|i| i as f64 * 0.37).collect();
    let before = counts.clone();
    s.transduce(&mut counts);
    assert_eq!(counts, before);
    let mut f = TactileFrame::default();
    f.cells[3] = 77;
    s.apply_faults(&mut f);
    s.send(0.0, &f);
    assert_eq!(s.deliver(0.0).cells[3], 77);
}

#[test]
fn a_calibration_error_scales_every_reading_by_one_over_one_plus_e() {
    // True newtons per count 1.25 x the controller's: 100 counts of load read 80.
    let mut s = sensor(ImperfectionOptions {
        calibration_error_fraction: 0.25,
        ..Default::default()
    });
    let mut counts = vec![100.0; CELLS_PER_FRAME];
    s.transduce(&mut counts);
    assert!(counts.iter().all(|&v| (v - 80.0).abs() < 1e-12));
}

#[test]
fn a_pad_gain_is_one_number_per_matrix_and_scales_with_sigma() {
    let o = |sigma| ImperfectionOptions {
        pad_gain_sigma: sigma,
        ..Default::default()
    };
    let a = sensor(o(0.1));
    let b = sensor(o(0.2));
    for m in MatrixLayout::all() {
        let g = a.gains()[m.offset];
        assert!(
            a.gains()[m.offset..m.offset + m.cells()]
                .iter()
                .all(|&v| v == g),
            "matrix {}",
            m.matrix
        );
        // exp(2 sigma z) = exp(sigma z)^2: the same draw z at both sigmas.
        let h = b.gains()[m.offset];
        assert!((h - g * g).abs() < 1e-12, "{h} vs {g}^2");
        assert!(g != 1.0);
    }
    // The map is applied as drawn: load 200 on every cell reads 200 g.
    let mut s = sensor(o(0.1));
    let mut counts = vec![200.0; CELLS_PER_FRAME];
    s.transduce(&mut counts);
    for (i, v) in counts.iter().enumerate() {
        assert!((v - 200.0 * a.gains()[i]).abs() < 1e-9);
    }
}

#[test]
fn cell_gains_are_lognormal_with_median_one() {
    let sigma = 0.1;
    let s = sensor(ImperfectionOptions {
        cell_gain_sigma: sigma,
        ..Default::default()
    });
    let logs: Vec<f64> = s.gains().iter().map(|g| g.ln() / sigma).collect();
    let n = logs.len() as f64;
    let mean = logs.iter().sum::<f64>() / n;
    let var = logs.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / (n - 1.0);
    // 486 standard normal draws: the mean is within 4 standard errors (4 / sqrt 486 = 0.18)
    // of 0, the variance within 25 % of 1.
    assert!(mean.abs() < 0.18, "{mean}");
    assert!((var - 1.0).abs() < 0.25, "{var}");
    // Every cell has its own gain.
    assert!(s.gains()[0] != s.gains()[1]);
    // Combined with a calibration error, the map is divided by 1 + e.
    let c = sensor(ImperfectionOptions {
        cell_gain_sigma: sigma,
        calibration_error_fraction: -0.2,
        ..Default::default()
    });
    for (g, h) in s.gains().iter().zip(c.gains()) {
        assert!((h - g / 0.8).abs() < 1e-12);
    }
}

#[test]
fn crosstalk_of_one_loaded_cell_reaches_its_four_neighbours_only() {
    let mut s = sensor(ImperfectionOptions {
        crosstalk_fraction: 0.05,
        ..Default::default()
    });
    let m = Matrix::F1Distal.layout();
    let mut counts = vec![0.0; CELLS_PER_FRAME];
    counts[cell(&m, 6, 2)] = 1000.0;
    s.transduce(&mut counts);
    let mut expected = vec![0.0; CELLS_PER_FRAME];
    expected[cell(&m, 6, 2)] = 1000.0;
    for (r, c) in [(5, 2), (7, 2), (6, 1), (6, 3)] {
        expected[cell(&m, r, c)] = 50.0;
    }
    for i in 0..CELLS_PER_FRAME {
        assert!(
            (counts[i] - expected[i]).abs() < 1e-12,
            "cell {i}: {} vs {}",
            counts[i],
            expected[i]
        );
    }
    // At the pad's side edge a cell has 3 neighbours, and nothing leaks into the next matrix.
    let mut counts = vec![0.0; CELLS_PER_FRAME];
    let p = Matrix::F1Proximal.layout();
    counts[cell(&p, p.cells_y - 1, 0)] = 400.0;
    s.transduce(&mut counts);
    let total: f64 = counts.iter().sum();
    assert!((total - (400.0 + 2.0 * 20.0)).abs() < 1e-12, "{total}");
    assert_eq!(counts[m.offset], 0.0);
}

#[test]
fn a_held_step_load_creeps_up_with_the_first_order_closed_form_and_lags_down() {
    let (a, tau) = (0.1, 2.0);
    let mut s = sensor(ImperfectionOptions {
        hysteresis_fraction: a,
        creep_time_constant_s: tau,
        ..Default::default()
    });
    let m = Matrix::ThumbDistal.layout();
    let i = cell(&m, 4, 3);
    let load = 500.0;
    let held_frames = 120; // 4 s = 2 tau
    for n in 0..held_frames {
        let mut counts = vec![0.0; CELLS_PER_FRAME];
        counts[i] = load;
        s.transduce(&mut counts);
        let t = (n + 1) as f64 * PERIOD_S;
        let closed = load * (1.0 + a * (1.0 - (-t / tau).exp()));
        assert!(
            (counts[i] - closed).abs() < 1e-9,
            "frame {n}: {} vs {closed}",
            counts[i]
        );
    }
    // After 2 tau the reading is 1 + 0.1 (1 - e^-2) = 1.08647 of the load.
    let s_end = load * (1.0 - (-(held_frames as f64) * PERIOD_S / tau).exp());
    assert!((s_end / load - (1.0 - (-2.0f64).exp())).abs() < 1e-12);
    for k in 0..60 {
        let mut counts = vec![0.0; CELLS_PER_FRAME];
        s.transduce(&mut counts);
        let closed = a * s_end * (-((k + 1) as f64) * PERIOD_S / tau).exp();
        assert!(
            (counts[i] - closed).abs() < 1e-9,
            "release frame {k}: {} vs {closed}",
            counts[i]
        );
    }
}

fn frame_made_at(k: u32) -> TactileFrame {
    let mut f = TactileFrame {
        timestamp_ms: k,
        ..Default::default()
    };
    f.cells[0] = k as u16;
    f
}

/// Frames made every 1/30 s, delivery ticked at every frame time (after the frame is sent):
/// which frame (by its index) the reader sees at each frame time.
fn seen_at_frame_times(o: ImperfectionOptions, frames: u32) -> Vec<u16> {
    let mut s = sensor(o);
    (0..frames)
        .map(|k| {
            let t = f64::from(k) * PERIOD_S;
            s.send(t, &frame_made_at(k));
            s.deliver(t).cells[0]
        })
        .collect()
}

#[test]
fn latency_is_counted_in_frames() {
    // Two frame periods late: at frame time k the reader sees frame k - 2.
    let two = seen_at_frame_times(
        ImperfectionOptions {
            latency_ms: 2000.0 / 30.0,
            ..Default::default()
        },
        30,
    );
    for (k, &v) in two.iter().enumerate() {
        assert_eq!(
            usize::from(v),
            k.saturating_sub(2),
            "frame time {k}: {two:?}"
        );
    }
    // No latency: the reader sees the frame just made.
    let none = seen_at_frame_times(ImperfectionOptions::default(), 30);
    assert_eq!(none, (0..30).collect::<Vec<u16>>());
    // Between frame times (the simulator ticks every physics step) a frame arrives at the
    // first tick at or after it is made plus the latency: made at 35 ms, 66.7 ms late, it is
    // not there at 100 ms and is at 105 ms.
    let mut s = sensor(ImperfectionOptions {
        latency_ms: 2000.0 / 30.0,
        ..Default::default()
    });
    s.send(0.035, &frame_made_at(1));
    assert_eq!(s.deliver(0.100).cells[0], 0);
    assert_eq!(s.deliver(0.105).cells[0], 1);
    // 33 ms (just under one period of 33.3 ms): the frame arrives before the next one is
    // made but after its own, so at frame time k the reader still sees k - 1.
    let one = seen_at_frame_times(
        ImperfectionOptions {
            latency_ms: 33.0,
            ..Default::default()
        },
        30,
    );
    for (k, &v) in one.iter().enumerate() {
        assert_eq!(
            usize::from(v),
            k.saturating_sub(1),
            "frame time {k}: {one:?}"
        );
    }
}

#[test]
fn a_dropped_frame_leaves_the_previous_one_to_be_read_again() {
    let all = seen_at_frame_times(
        ImperfectionOptions {
            drop_probability: 1.0,
            ..Default::default()
        },
        10,
    );
    assert!(all.iter().all(|&v| v == 0), "{all:?}");
    let seen = seen_at_frame_times(
        ImperfectionOptions {
            drop_probability: 0.3,
            ..Default::default()
        },
        3000,
    );
    // Each reading is the frame just made or an older one read again, never a newer one.
    let mut repeats = 0;
    for k in 1..seen.len() {
        assert!(seen[k] >= seen[k - 1] && usize::from(seen[k]) <= k);
        if seen[k] == seen[k - 1] {
            repeats += 1;
        }
    }
    // 2999 Bernoulli(0.3) drops: within 5 standard deviations (5 x 25 = 125) of 900.
    assert!((repeats - 900i32).abs() < 125, "{repeats}");
}

#[test]
fn dead_and_stuck_cells_read_their_fixed_value_and_grow_with_their_fraction() {
    let active: usize = MatrixLayout::all().iter().map(|m| m.active_cells()).sum();
    let faults = |dead: f64, stuck: f64| {
        let mut s = sensor(ImperfectionOptions {
            dead_cell_fraction: dead,
            stuck_cell_fraction: stuck,
            ..Default::default()
        });
        let mut f = TactileFrame::default();
        f.cells.iter_mut().for_each(|v| *v = 300);
        s.apply_faults(&mut f);
        f
    };
    let dead = faults(1.0, 0.0);
    let stuck = faults(0.0, 1.0);
    for m in MatrixLayout::all() {
        for row in 0..m.cells_y {
            for col in 0..CELLS_X {
                let i = cell(&m, row, col);
                if m.is_active(row, col) {
                    assert_eq!(dead.cells[i], 0);
                    assert!(stuck.cells[i] >= 1 && stuck.cells[i] != 300);
                } else {
                    // Masked cells are left to the caller (who zeroes them).
                    assert_eq!(dead.cells[i], 300);
                }
            }
        }
    }
    // The stuck readings are the same frame after frame.
    assert_eq!(faults(0.0, 1.0).cells, stuck.cells);
    let zeros = |f: &TactileFrame| f.cells.iter().filter(|&&v| v == 0).count();
    let few = faults(0.02, 0.0);
    let more = faults(0.1, 0.0);
    // The maps share their draws: every cell dead at 2 % is dead at 10 %.
    for i in 0..CELLS_PER_FRAME {
        if few.cells[i] == 0 {
            assert_eq!(more.cells[i], 0);
        }
    }
    // Binomial(active, p) counts within 5 standard deviations.
    for (f, p) in [(&few, 0.02), (&more, 0.1)] {
        let mean = active as f64 * p;
        let sd = (mean * (1.0 - p)).sqrt();
        assert!(
            (zeros(f) as f64 - mean).abs() < 5.0 * sd,
            "{p}: {}",
            zeros(f)
        );
    }
}

#[test]
fn the_strongest_imperfection_is_named_per_pad() {
    let mut s = sensor(ImperfectionOptions {
        crosstalk_fraction: 0.01,
        calibration_error_fraction: 0.5,
        ..Default::default()
    });
    let m = Matrix::F1Distal.layout();
    let mut counts = vec![0.0; CELLS_PER_FRAME];
    counts[cell(&m, 6, 2)] = 1000.0;
    s.transduce(&mut counts);
    let (kind, amount) = s.strongest(Matrix::F1Distal).unwrap();
    assert_eq!(format!("{kind:?}"), "Calibration");
    // (1000 + 4 x 10) x (1 - 1 / 1.5).
    assert!((amount - 1040.0 / 3.0).abs() < 1e-9, "{amount}");
    assert_eq!(s.strongest(Matrix::F1Proximal), None);
}

#[test]
fn bad_values_are_refused_with_the_key() {
    let bad = [
        ImperfectionOptions {
            cell_gain_sigma: -0.1,
            ..Default::default()
        },
        ImperfectionOptions {
            crosstalk_fraction: 0.5,
            ..Default::default()
        },
        ImperfectionOptions {
            hysteresis_fraction: 0.1,
            ..Default::default()
        },
        ImperfectionOptions {
            drop_probability: f64::NAN,
            ..Default::default()
        },
    ];
    let keys = [
        "cell_gain_sigma",
        "crosstalk_fraction",
        "creep_time_constant_s",
        "drop_probability",
    ];
    for (o, key) in bad.iter().zip(keys) {
        let e = o.validate().unwrap_err();
        assert_eq!(e.key, key, "{e}");
        assert!(e.to_string().starts_with(key), "{e}");
    }
}

/// The shipped cylinder scenario with `table` appended as `[world.tactile.imperfections]`.
fn cylinder_with(dir: &std::path::Path, table: &str) -> (std::path::PathBuf, usize) {
    let base = std::fs::read_to_string(root().join("scenarios/cylinder.toml")).unwrap();
    let text = format!("{base}\n[world.tactile.imperfections]\n{table}");
    let line = base.lines().count() + 3;
    let p = dir.join("imperfect.toml");
    std::fs::write(&p, text).unwrap();
    (p, line)
}

#[test]
fn a_bad_imperfection_in_a_scenario_exits_2_naming_the_key_and_the_line() {
    let dir = tempfile::tempdir().unwrap();
    for (table, key) in [
        (
            "dead_cell_fraction = 0.0\ncell_gain_sigma = -0.1\n",
            "cell_gain_sigma",
        ),
        ("latency_ms = -5.0\n", "latency_ms"),
    ] {
        let (p, first) = cylinder_with(dir.path(), table);
        let line = first + table.lines().position(|l| l.starts_with(key)).unwrap();
        let out = sdh2(&["run", p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        assert!(
            err.contains(&format!("imperfect.toml:{line}:"))
                && err.contains(&format!("world.tactile.imperfections.{key}")),
            "{}",
            text(&out)
        );
    }
    let (p, _) = cylinder_with(dir.path(), "dead_cells = 0.1\n");
    let out = sdh2(&["run", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("dead_cells"),
        "{}",
        text(&out)
    );
}

fn summary(p: &std::path::Path, out_dir: &std::path::Path, name: &str) -> String {
    let s = out_dir.join(name);
    let out = sdh2(&["run", p.to_str().unwrap(), "--summary", s.to_str().unwrap()]);
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", text(&out));
    std::fs::read_to_string(s).unwrap()
}

#[test]
fn the_simulator_applies_the_imperfections_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let plain = summary(
        &root().join("scenarios/cylinder.toml"),
        dir.path(),
        "a.json",
    );
    // An all-zero table is no imperfection at all.
    let (zero, _) = cylinder_with(dir.path(), "cell_gain_sigma = 0.0\nlatency_ms = 0.0\n");
    assert_eq!(summary(&zero, dir.path(), "b.json"), plain);
    let (p, _) = cylinder_with(
        dir.path(),
        "cell_gain_sigma = 0.2\ncrosstalk_fraction = 0.05\nhysteresis_fraction = 0.1\ncreep_time_constant_s = 2.0\nlatency_ms = 66.0\ndrop_probability = 0.1\n",
    );
    let one = summary(&p, dir.path(), "c.json");
    assert_eq!(summary(&p, dir.path(), "d.json"), one);
    assert_ne!(one, plain);
}

#[test]
fn the_real_hand_backend_says_it_ignores_the_imperfections() {
    let dir = tempfile::tempdir().unwrap();
    let (p, _) = cylinder_with(dir.path(), "cell_gain_sigma = 0.1\n");
    // No hand answers on this port: the backend fails to connect after the note.
    let out = sdh2(&[
        "run",
        p.to_str().unwrap(),
        "--backend",
        "sdh2",
        "--tcp",
        "127.0.0.1",
        "--sdh-port",
        "9",
        "--dsa-port",
        "9",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("[world.tactile.imperfections]") && err.contains("ignores"),
        "{}",
        text(&out)
    );
    assert_ne!(out.status.code(), Some(0), "{}", text(&out));
}
