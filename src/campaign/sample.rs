//! Drawing one run of a campaign: its seed and the values of the varied fields, from the
//! campaign seed and the run index alone (so sharding and job counts cannot change them).

use super::path::FieldPath;
use super::spec::{Campaign, Distribution, conform};
use crate::scenario::{Scenario, scenario_from_table};
use crate::sim::ObjectShape;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// One planned run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPlan {
    /// Run index.
    pub run: u64,
    /// The run's seed (the scenario's `seed`: tactile noise and every other random process).
    pub seed: u64,
    /// The drawn value of each varied field, in the campaign's order.
    pub values: Vec<toml::Value>,
    /// The scenario to run, or why the drawn values make it invalid.
    pub scenario: Result<Scenario, String>,
    /// The base scenario's tree with `[set]`, the drawn values and the run's seed applied:
    /// written out, it is a scenario file that runs exactly this run.
    pub table: toml::Table,
}

/// The random stream of run `run`: ChaCha8 seeded by the campaign seed, one stream per run.
fn stream(campaign_seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(campaign_seed);
    rng.set_stream(run);
    rng
}

fn draw(base: &toml::Value, d: &Distribution, rng: &mut ChaCha8Rng) -> Result<toml::Value, String> {
    use toml::Value as V;
    let base_f = base.as_float().unwrap_or(0.0);
    let uniform = |rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]| {
        if lo == hi {
            lo
        } else {
            rng.random_range(lo..=hi)
        }
    };
    let v = match d {
        Distribution::Uniform(r) => V::Float(uniform(rng, *r)),
        Distribution::Offset(r) => V::Float(base_f + uniform(rng, *r)),
        Distribution::Scale(r) => V::Float(base_f * uniform(rng, *r)),
        Distribution::Normal([m, s]) => {
            let n = Normal::new(*m, *s).map_err(|e| format!("normal [{m}, {s}]: {e}"))?;
            V::Float(n.sample(rng))
        }
        Distribution::UniformInt([lo, hi]) => V::Integer(rng.random_range(*lo..=*hi)),
        Distribution::Choice(values) => values[rng.random_range(0..values.len())].clone(),
    };
    conform(base, v)
}

/// Plan run `run` of `c`: draw its seed, then each varied field in order, and build the
/// scenario. Invalid draws are reported in `scenario`, naming the run and the fields.
pub fn plan_run(c: &Campaign, run: u64) -> RunPlan {
    let mut rng = stream(c.seed, run);
    let seed = rng.next_u64();
    let mut values = Vec::with_capacity(c.vary.len());
    let mut tree = c.base.clone();
    let mut problem: Option<String> = None;
    for v in &c.vary {
        match draw(&v.base, &v.distribution, &mut rng) {
            Ok(x) => {
                if let Err(e) = v.path.set(&mut tree, x.clone()) {
                    problem.get_or_insert(e.to_string());
                }
                values.push(x);
            }
            Err(e) => {
                problem.get_or_insert(format!("{}: {e}", v.path));
                values.push(toml::Value::String(String::new()));
            }
        }
    }
    let scenario = match problem {
        Some(p) => Err(format!("run {run}: {p}")),
        None => scenario_from_table(tree.clone(), &c.scenario_path)
            .map(|mut s| {
                s.seed = seed;
                s
            })
            .map_err(|e| {
                let drawn: Vec<String> = c
                    .vary
                    .iter()
                    .zip(&values)
                    .map(|(v, x)| format!("{} = {}", v.path, format_value(x)))
                    .collect();
                format!("run {run} ({}): {e}", drawn.join(", "))
            }),
    };
    // toml integers are i64: a larger seed is written as a decimal string, which the
    // scenario's `seed` also accepts.
    let seed_value = i64::try_from(seed).map_or_else(
        |_| toml::Value::String(seed.to_string()),
        toml::Value::Integer,
    );
    tree.insert("seed".to_owned(), seed_value);
    // A mesh object's path is relative to the base scenario's folder: the table names the
    // file the loader resolved, absolute, so that it runs from any folder.
    if let Ok(s) = &scenario
        && let ObjectShape::Mesh { path, .. } = &s.world.object.shape
        && let Ok(abs) = std::path::absolute(path)
        && let Ok(field) = FieldPath::parse("world.object.shape.path")
    {
        let _ = field.set(&mut tree, toml::Value::String(abs.display().to_string()));
    }
    RunPlan {
        run,
        seed,
        values,
        scenario,
        table: tree,
    }
}

/// A drawn value as it is written in the CSV: numbers in Rust's shortest round-trip form,
/// strings bare, anything else as inline TOML.
pub fn format_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format!("{f}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::String(s) => s.clone(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_by_run_and_repeat_by_seed() {
        let a = stream(1, 0).next_u64();
        assert_eq!(a, stream(1, 0).next_u64());
        assert_ne!(a, stream(1, 1).next_u64());
        assert_ne!(a, stream(2, 0).next_u64());
    }

    #[test]
    fn offsets_and_scales_use_the_base() {
        let mut rng = stream(3, 0);
        let base = toml::Value::Float(10.0);
        for _ in 0..100 {
            let o = draw(&base, &Distribution::Offset([-1.0, 1.0]), &mut rng).unwrap();
            let o = o.as_float().unwrap();
            assert!((9.0..=11.0).contains(&o), "{o}");
            let s = draw(&base, &Distribution::Scale([0.5, 0.6]), &mut rng).unwrap();
            let s = s.as_float().unwrap();
            assert!((5.0..=6.0).contains(&s), "{s}");
        }
        let i = draw(
            &toml::Value::Integer(5),
            &Distribution::UniformInt([2, 2]),
            &mut rng,
        );
        assert_eq!(i, Ok(toml::Value::Integer(2)));
    }
}
