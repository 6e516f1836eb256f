//! Convergence diagnostics over several chains' traces: split R-hat and effective sample size
//! (Gelman et al., *Bayesian Data Analysis*, 3rd ed., §11.4–11.5; the estimators Stan uses), and
//! the rule that says when chains count as converged.

use crate::plan_state::PlanState;

/// Split R-hat: each chain is cut in two halves, and the between-half variance compared with
/// the within-half variance. Near 1 when the chains agree; `None` without enough draws.
pub fn split_rhat(chains: &[Vec<f64>]) -> Option<f64> {
    let halves = split(chains)?;
    let (w, var_plus) = variances(&halves)?;
    if w <= 0.0 {
        // Every half constant: agreement iff they hold the same constant.
        let first = halves[0][0];
        let same = halves.iter().all(|h| h.iter().all(|&x| x == first));
        return Some(if same { 1.0 } else { f64::INFINITY });
    }
    Some((var_plus / w).sqrt())
}

/// Effective sample size of the draws of all chains (split), by Geyer's initial monotone
/// sequence of summed autocorrelation pairs.
pub fn ess(chains: &[Vec<f64>]) -> Option<f64> {
    let halves = split(chains)?;
    let m = halves.len() as f64;
    let n = halves[0].len();
    let (w, var_plus) = variances(&halves)?;
    if w <= 0.0 || var_plus <= 0.0 {
        return Some(m * n as f64);
    }
    // ρ_t = 1 − (W − mean autocovariance at lag t) / var+.
    let means: Vec<f64> = halves.iter().map(|h| mean(h)).collect();
    let rho = |t: usize| -> f64 {
        let acov: f64 = halves
            .iter()
            .zip(&means)
            .map(|(h, &mu)| {
                let s: f64 = (0..n - t).map(|i| (h[i] - mu) * (h[i + t] - mu)).sum();
                s / n as f64
            })
            .sum::<f64>()
            / m;
        1.0 - (w - acov) / var_plus
    };
    let mut tau = -1.0; // τ = −1 + 2 Σ_{pairs} (ρ_{2k} + ρ_{2k+1})
    let mut last_pair = f64::INFINITY;
    let mut t = 0;
    // Lags beyond half the sequence are too noisy to use (and would make this quadratic).
    while t + 1 < n / 2 {
        let pair = rho(t) + rho(t + 1);
        if pair <= 0.0 {
            break;
        }
        let pair = pair.min(last_pair); // monotone
        tau += 2.0 * pair;
        last_pair = pair;
        t += 2;
    }
    Some(m * n as f64 / tau.max(1.0 / (m * n as f64).ln().max(1.0)))
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Each chain cut into halves of equal length (the shortest chain sets it).
fn split(chains: &[Vec<f64>]) -> Option<Vec<&[f64]>> {
    let n = chains.iter().map(Vec::len).min()? / 2;
    if n < 2 || chains.iter().any(|c| c.iter().any(|x| !x.is_finite())) {
        return None;
    }
    Some(chains.iter().flat_map(|c| [&c[..n], &c[n..2 * n]]).collect())
}

/// (W, var+) of equal-length sequences.
fn variances(seqs: &[&[f64]]) -> Option<(f64, f64)> {
    let m = seqs.len() as f64;
    let n = seqs[0].len() as f64;
    if m < 2.0 || n < 2.0 {
        return None;
    }
    let means: Vec<f64> = seqs.iter().map(|s| mean(s)).collect();
    let grand = mean(&means);
    let b = n / (m - 1.0) * means.iter().map(|mu| (mu - grand).powi(2)).sum::<f64>();
    let w = seqs
        .iter()
        .zip(&means)
        .map(|(s, &mu)| s.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / (n - 1.0))
        .sum::<f64>()
        / m;
    Some((w, (n - 1.0) / n * w + b / n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn independent_draws_have_rhat_near_one_and_full_ess() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let chains: Vec<Vec<f64>> = (0..4).map(|_| (0..2000).map(|_| rng.random::<f64>()).collect()).collect();
        let r = split_rhat(&chains).unwrap();
        assert!((r - 1.0).abs() < 0.01, "rhat {r}");
        let e = ess(&chains).unwrap();
        assert!(e > 5000.0 && e < 11000.0, "ess {e} of 8000 independent draws");
    }

    #[test]
    fn chains_stuck_apart_have_large_rhat() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let chains: Vec<Vec<f64>> =
            (0..4).map(|c| (0..500).map(|_| c as f64 + 0.1 * rng.random::<f64>()).collect()).collect();
        assert!(split_rhat(&chains).unwrap() > 3.0);
    }

    #[test]
    fn a_random_walk_has_small_ess() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let chains: Vec<Vec<f64>> = (0..2)
            .map(|_| {
                let mut x = 0.0;
                (0..2000)
                    .map(|_| {
                        x = 0.99 * x + rng.random::<f64>() - 0.5;
                        x
                    })
                    .collect()
            })
            .collect();
        let e = ess(&chains).unwrap();
        assert!(e < 200.0, "ess {e} of a strongly autocorrelated walk");
    }
}

/// When chains count as converged. A shared wrong mode fools R-hat and ESS of the log posterior
/// alone — four chains that all sit in one invalid region agree perfectly — so the rule also asks
/// that the chains agree on what their plans hold and on the best plan each has found, and that
/// the best plan not be invalid when a valid one has been seen:
///
/// - split R-hat of the log posterior below `rhat`, and at least `min_ess` effective samples;
/// - split R-hat of the validity indicator, and of the inclusion indicator of every element,
///   below `indicator_rhat` (an indicator constant and equal in every chain counts as agreeing);
/// - every chain's best plan within `best_margin` nats of the best any chain found;
/// - the best plan valid, unless no chain has seen a valid plan.
///
/// One definition for the `converged` flag of every summary, from `infer` and from the daemon
/// (which goes on a little past it, see `SamplingSettings::stop_ess`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    pub rhat: f64,
    pub min_ess: f64,
    pub indicator_rhat: f64,
    pub best_margin: f64,
}

impl Convergence {
    /// The thresholds: Gelman's 1.05 for the log posterior (Stan's default warning is 1.05 too),
    /// a looser 1.1 for 0/1 indicators (whose split R-hat is noisier on a few hundred draws), and
    /// one nat between chains' best plans (a plan e times likelier than what a chain found is
    /// one the chain should have visited).
    pub const DEFAULT: Convergence = Convergence { rhat: 1.05, min_ess: 100.0, indicator_rhat: 1.1, best_margin: 1.0 };

    /// The assessment of chains from what they sampled, and of the plan to be returned (its
    /// log posterior and validity: the best a chain visited, or better, found by climbing).
    pub fn assess(&self, chains: &[ChainEvidence<'_>], returned: (f64, bool)) -> Assessment {
        let traces: Vec<Vec<f64>> = chains.iter().map(|c| c.samples.iter().map(|s| s.1).collect()).collect();
        let rhat = split_rhat(&traces);
        let ess_value = ess(&traces);
        let validity: Vec<Vec<f64>> = chains.iter().map(|c| c.samples.iter().map(|s| f64::from(u8::from(s.2))).collect()).collect();
        let validity_rhat = split_rhat(&validity);
        let n = chains.iter().flat_map(|c| c.samples.iter().map(|s| s.0.universe_len())).max().unwrap_or(0);
        let mut inclusion_rhat: Option<(usize, f64)> = None;
        for x in 0..n {
            let held: Vec<Vec<f64>> = chains
                .iter()
                .map(|c| c.samples.iter().map(|s| f64::from(u8::from(x < s.0.universe_len() && s.0.step_of(x).is_some()))).collect())
                .collect();
            if let Some(r) = split_rhat(&held)
                && inclusion_rhat.is_none_or(|w| r > w.1)
            {
                inclusion_rhat = Some((x, r));
            }
        }
        let chain_best: Vec<f64> = chains.iter().map(|c| c.best).collect();
        let best = chain_best.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut best_valid = chains.iter().filter_map(|c| c.best_valid).fold(None, |a: Option<f64>, b| Some(a.map_or(b, |a| a.max(b))));
        let (returned_lp, map_valid) = returned;
        if map_valid {
            best_valid = Some(best_valid.map_or(returned_lp, |v| v.max(returned_lp)));
        }

        let mut reasons = Vec::new();
        match rhat {
            None => reasons.push(NotConverged::TooFewSamples),
            Some(r) if r >= self.rhat => reasons.push(NotConverged::LogPosteriorRhat(r)),
            Some(_) => {}
        }
        if ess_value.is_some_and(|e| e < self.min_ess) {
            reasons.push(NotConverged::FewEffectiveSamples(ess_value.unwrap_or(0.0)));
        }
        if let Some(r) = validity_rhat.filter(|r| *r >= self.indicator_rhat) {
            reasons.push(NotConverged::ValidityRhat(r));
        }
        if let Some((x, r)) = inclusion_rhat.filter(|w| w.1 >= self.indicator_rhat) {
            reasons.push(NotConverged::InclusionRhat { element: x, rhat: r });
        }
        let worst = chain_best.iter().copied().fold(f64::INFINITY, f64::min);
        if chains.len() > 1 && best - worst > self.best_margin {
            reasons.push(NotConverged::BestPlansDisagree(best - worst));
        }
        if returned_lp - best > self.best_margin {
            reasons.push(NotConverged::ClimbFoundBetter(returned_lp - best));
        }
        if !map_valid && let Some(v) = best_valid {
            reasons.push(NotConverged::InvalidWhileValidSeen { valid: v, best: returned_lp });
        }
        Assessment { rhat, ess: ess_value, validity_rhat, inclusion_rhat, chain_best, best_valid, map_valid, reasons }
    }
}

/// One chain as the convergence rule sees it.
#[derive(Debug, Clone)]
pub struct ChainEvidence<'a> {
    /// Its recent samples: plan, log posterior, validity.
    pub samples: Vec<(&'a PlanState, f64, bool)>,
    /// The best log posterior it has visited, whether that plan is valid, and the best log
    /// posterior of a valid plan it has visited.
    pub best: f64,
    pub best_is_valid: bool,
    pub best_valid: Option<f64>,
}

/// Why chains do not count as converged, each with its figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NotConverged {
    TooFewSamples,
    LogPosteriorRhat(f64),
    FewEffectiveSamples(f64),
    ValidityRhat(f64),
    InclusionRhat { element: usize, rhat: f64 },
    BestPlansDisagree(f64),
    /// Climbing from the chains' plans found one this much better than any chain visited.
    ClimbFoundBetter(f64),
    InvalidWhileValidSeen { valid: f64, best: f64 },
}

impl NotConverged {
    /// In words, for people (`name` gives an element's notation).
    pub fn explain(&self, c: &Convergence, name: &dyn Fn(usize) -> String) -> String {
        match *self {
            NotConverged::TooFewSamples => "too few samples yet for R-hat".to_string(),
            NotConverged::LogPosteriorRhat(r) => format!("the chains' log posteriors disagree (R-hat {r:.3}, needs < {})", c.rhat),
            NotConverged::FewEffectiveSamples(e) => format!("{e:.0} effective samples, needs {}", c.min_ess),
            NotConverged::ValidityRhat(r) => format!("the chains disagree on whether the plan is valid (R-hat {r:.2}, needs < {})", c.indicator_rhat),
            NotConverged::InclusionRhat { element, rhat } => {
                format!("the chains disagree on whether {} is in the plan (R-hat {rhat:.2}, needs < {})", name(element), c.indicator_rhat)
            }
            NotConverged::BestPlansDisagree(d) => format!("the chains' best plans are {d:.1} nats apart (at most {} allowed)", c.best_margin),
            NotConverged::ClimbFoundBetter(d) => format!("climbing from the chains' plans found one {d:.1} nats better than any chain visited"),
            NotConverged::InvalidWhileValidSeen { valid, best } => {
                format!("the best plan ({best:.1}) is invalid while a valid plan ({valid:.1}) has been seen")
            }
        }
    }
}

/// What the convergence rule found.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    pub rhat: Option<f64>,
    pub ess: Option<f64>,
    pub validity_rhat: Option<f64>,
    /// The element whose inclusion the chains disagree on most, and its R-hat.
    pub inclusion_rhat: Option<(usize, f64)>,
    pub chain_best: Vec<f64>,
    pub best_valid: Option<f64>,
    pub map_valid: bool,
    /// Empty when converged.
    pub reasons: Vec<NotConverged>,
}

impl Assessment {
    pub fn converged(&self) -> bool {
        self.reasons.is_empty()
    }

    /// Converged, and with at least `min_ess` effective samples: when chains may stop (the
    /// daemon's live chains, and the offline run's, [`crate::sampler::Schedule::stop_ess`]).
    pub fn converged_with_ess(&self, min_ess: f64) -> bool {
        self.converged() && self.ess.is_some_and(|e| e >= min_ess)
    }
}
