//! The paper sampler's Gibbs step for the latent steps `s_t`: for each utterance, a draw from
//! the exact conditional `p(s_t | plan, p_t, s'_t) ∝ p(s'_t | s_t) Π_n q_n(s_t^n)`.
//!
//! That conditional is a two-part mixture: with weight `Π_n Σ_j q_n(j)` the steps are
//! independent (`s_t^n ∝ q_n`), and with weight `(e^β − 1)·D_t` they keep the utterance's
//! order (each set's mentions at one step, the sets' steps increasing), drawn by
//! backward sampling through the same dynamic programme that computes `D_t`.

use rand::Rng;

use crate::model::{Latents, Model, q};
use crate::plan_state::PlanState;

/// Draws every utterance's latent steps given the plan (which must not be empty).
pub fn sample_latents(model: &Model, plan: &PlanState, rng: &mut impl Rng) -> Latents {
    let k = plan.num_steps();
    assert!(k > 0, "latent steps need a plan with steps");
    let t = plan.len() as f64;
    let p = model.params();
    let w_t = p.w_p / t;
    let noise = (1.0 - p.w_p) / (model.universe_len() as f64 * t);
    let e_beta_1 = p.beta.exp() - 1.0;
    let mut steps = Vec::with_capacity(model.observations().len());
    let mut qs: Vec<Vec<f64>> = Vec::new();
    for obs in model.observations() {
        qs.clear();
        for m in obs.mentions() {
            qs.push((0..k).map(|j| q(m, plan, j, noise, w_t, p.wildcard)).collect());
        }
        let independent: f64 = qs.iter().map(|row| row.iter().sum::<f64>()).product();
        // F[r][j]: the ordered sum over the first r+1 sets with set r at step j.
        let levels = obs.levels.len();
        let mut f: Vec<Vec<f64>> = Vec::with_capacity(levels);
        let mut n0 = 0;
        for (r, level) in obs.levels.iter().enumerate() {
            let row: Vec<f64> = (0..k)
                .map(|j| {
                    let local: f64 = (n0..n0 + level.len()).map(|n| qs[n][j]).product();
                    let before: f64 = if r == 0 { 1.0 } else { f[r - 1][..j].iter().sum() };
                    local * before
                })
                .collect();
            f.push(row);
            n0 += level.len();
        }
        let consistent: f64 = if levels <= k { f[levels - 1].iter().sum() } else { 0.0 };
        let weight_ordered = e_beta_1 * consistent;
        let mut s = vec![0u16; obs.len()];
        if rng.random::<f64>() * (independent + weight_ordered) < weight_ordered {
            // Backward: the last set's step, then each earlier set's strictly before.
            let mut limit = k;
            let mut n_end = obs.len();
            for r in (0..levels).rev() {
                let j = draw(&f[r][..limit], rng);
                let size = obs.levels[r].len();
                for slot in &mut s[n_end - size..n_end] {
                    *slot = j as u16;
                }
                n_end -= size;
                limit = j;
            }
        } else {
            for (n, row) in qs.iter().enumerate() {
                s[n] = draw(row, rng) as u16;
            }
        }
        steps.push(s);
    }
    Latents { steps }
}

/// An index drawn with probability proportional to `weights`.
fn draw(weights: &[f64], rng: &mut impl Rng) -> usize {
    let total: f64 = weights.iter().sum();
    let mut u = rng.random::<f64>() * total;
    for (i, w) in weights.iter().enumerate() {
        if u < *w {
            return i;
        }
        u -= w;
    }
    weights.iter().rposition(|w| *w > 0.0).unwrap_or(0)
}
