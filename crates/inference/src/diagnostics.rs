//! Convergence diagnostics over several chains' traces: split R-hat and effective sample size
//! (Gelman et al., *Bayesian Data Analysis*, 3rd ed., §11.4–11.5; the estimators Stan uses).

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

/// When chains count as converged: split R-hat of the log posterior below `rhat` and at least
/// `min_ess` effective samples. One definition for the `converged` flag of every summary,
/// from `infer` and from the daemon (which goes on a little past it, see
/// `SamplingSettings::stop_ess`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    pub rhat: f64,
    pub min_ess: f64,
}

impl Convergence {
    pub const DEFAULT: Convergence = Convergence { rhat: 1.05, min_ess: 100.0 };

    pub fn reached(&self, rhat: Option<f64>, ess: Option<f64>) -> bool {
        rhat.is_some_and(|r| r < self.rhat) && ess.is_some_and(|e| e >= self.min_ess)
    }
}
