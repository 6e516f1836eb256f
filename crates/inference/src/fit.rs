//! Fitting a model's constants on training sessions: coordinate ascent over a grid, scored by
//! the returned plan's accuracy over every training session of every corpus and every condition
//! asked for — the paper's three metrics (% Inferred, % Noise Rej, % Seq) and, as a fourth of
//! equal weight, the recall of the true plan's predicates. Recall, because the paper's three
//! do not count a true predicate left out (% Inferred is a precision, % Seq is measured on the
//! correct predicates only): fitted on them alone, the mixture model learnt to explain
//! mentions away and returned plans missing 45% of the true plan under No PDDL.
//!
//! Accuracy rather than marginal likelihood, because the likelihood of the true plans cannot be
//! compared across constants without the normaliser over all plans, and what a user is given is
//! the returned plan. Each configuration runs the same sessions with the same seeds, so two
//! configurations differ by their constants and by the sampler's randomness only as far as the
//! constants change the chains' paths.

use std::sync::Arc;

use mission::Mission;

use crate::corpus::{Session, Split};
use crate::eval::{Condition, Mean, evaluate};
use crate::model::Params;
use crate::sampler::{SamplerKind, Schedule};

/// One constant and the values to try.
#[derive(Debug, Clone)]
pub struct Axis {
    pub name: &'static str,
    pub values: Vec<f64>,
}

/// The mixture model's grid.
pub fn mixture_grid() -> Vec<Axis> {
    vec![
        Axis { name: "late_weight", values: vec![0.0, -0.5, -1.0, -2.0, -3.0, -5.0] },
        Axis { name: "overlap_weight", values: vec![0.0, -0.5, -1.0, -2.0, -3.0, -5.0] },
        Axis { name: "shared_late_weight", values: vec![0.0, -0.5, -1.0, -2.0, -3.0, -5.0] },
        Axis { name: "coarse_beta", values: vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0] },
        Axis { name: "redundant_weight", values: vec![0.0, -0.5, -1.0, -2.0, -3.0, -5.0] },
        Axis { name: "delay_weight", values: vec![0.0, -0.5, -1.0, -2.0, -3.0, -5.0] },
        Axis { name: "revised_weight", values: vec![0.0, -0.5, -1.0, -2.0, -3.0, -5.0] },
        Axis { name: "unordered_share", values: vec![0.0, 0.5, 0.8, 1.0] },
        Axis { name: "step_weight", values: vec![0.0, -0.25, -0.5, -1.0, -1.5, -2.5] },
        Axis { name: "relevance_last", values: vec![-1.0, 0.0, 1.0, 2.0, 3.0, 5.0] },
        Axis { name: "relevance_first", values: vec![-4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0] },
        Axis { name: "w_p", values: vec![0.6, 0.7, 0.8, 0.9] },
        Axis { name: "beta", values: vec![3.0, 5.0, 7.0] },
        Axis { name: "alpha", values: vec![5.0, 10.0, 15.0] },
    ]
}

/// The constant of `params` named `name` (one of the grid's axes).
fn constant<'a>(params: &'a mut Params, name: &str) -> &'a mut f64 {
    match name {
        "w_p" => &mut params.w_p,
        "alpha" => &mut params.alpha,
        "beta" => &mut params.beta,
        "relevance_first" => &mut params.relevance_first,
        "relevance_last" => &mut params.relevance_last,
        "step_weight" => &mut params.step_weight,
        "late_weight" => &mut params.late_weight,
        "overlap_weight" => &mut params.overlap_weight,
        "shared_late_weight" => &mut params.shared_late_weight,
        "coarse_beta" => &mut params.coarse_beta,
        "redundant_weight" => &mut params.redundant_weight,
        "delay_weight" => &mut params.delay_weight,
        "revised_weight" => &mut params.revised_weight,
        "unordered_share" => &mut params.unordered_share,
        other => panic!("no constant {other}"),
    }
}

/// `params` with the constant named `name` set to `v`.
fn with(mut params: Params, name: &str, v: f64) -> Params {
    *constant(&mut params, name) = v;
    params
}

fn get(mut params: Params, name: &str) -> f64 {
    *constant(&mut params, name)
}

/// What a fit is run on.
pub struct Training<'a> {
    /// Each corpus's mission and sessions (only the training split is used).
    pub corpora: &'a [(Arc<Mission>, Vec<Session>)],
    pub conditions: &'a [Condition],
    pub schedule: Schedule,
    pub seed: u64,
}

impl Training<'_> {
    /// The fit's score (see the module's comment) over every training session and condition.
    pub fn score(&self, params: Params) -> Result<f64, String> {
        let mut means = Vec::new();
        for (c, (mission, sessions)) in self.corpora.iter().enumerate() {
            for (ci, condition) in self.conditions.iter().enumerate() {
                for (si, s) in sessions.iter().enumerate().filter(|(_, s)| s.split == Split::Train) {
                    let seed = self.seed.wrapping_mul(1_000_003).wrapping_add((c * 1_000_000 + ci * 10_000 + si) as u64);
                    let o = evaluate(mission, s, condition, SamplerKind::Marginal, &self.schedule, params, seed)?;
                    means.push(Mean::of(&[o.returned]));
                }
            }
        }
        let m = Mean::of_means(&means);
        Ok((3.0 * m.average + m.recall) / 4.0)
    }

    /// Coordinate ascent from `start` over `grid`, `passes` times; `progress` hears each score.
    pub fn fit(&self, start: Params, grid: &[Axis], passes: usize, mut progress: impl FnMut(&Params, f64)) -> Result<(Params, f64), String> {
        let mut best = start;
        let mut best_score = self.score(best)?;
        progress(&best, best_score);
        for _ in 0..passes {
            let mut moved = false;
            for axis in grid {
                for &v in &axis.values {
                    if get(best, axis.name) == v {
                        continue;
                    }
                    let p = with(best, axis.name, v);
                    let score = self.score(p)?;
                    progress(&p, score);
                    if score > best_score + 1e-9 {
                        best = p;
                        best_score = score;
                        moved = true;
                    }
                }
            }
            if !moved {
                break;
            }
        }
        Ok((best, best_score))
    }
}
