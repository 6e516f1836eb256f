//! The Metropolis-Hastings kernel: given a move's proposal and the model's score, accept or
//! reject. The chain state caches its log likelihood and validity, so a step scores only the
//! proposed plan.

use rand::Rng;

use crate::model::{Model, PlanChecker};
use crate::moves::Move;
use crate::plan_state::PlanState;

/// A chain's current plan with its cached scores.
#[derive(Debug, Clone)]
pub struct ChainState {
    pub plan: PlanState,
    /// Log likelihood under the chain's target (marginal, or conditional on latents).
    pub log_lik: f64,
    pub valid: bool,
}

impl ChainState {
    /// A chain at `plan`; the checker starts tracking it.
    pub fn new(plan: PlanState, log_lik: f64, checker: &mut PlanChecker) -> Self {
        let valid = checker.set_current(&plan);
        ChainState { plan, log_lik, valid }
    }

    /// `log p(plan) + log likelihood`, up to a constant.
    pub fn log_density(&self, model: &Model) -> f64 {
        model.log_prior(self.valid) + self.log_lik
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    Accepted,
    Rejected,
    /// The move did not apply; nothing was proposed.
    Stayed,
}

/// One MH step. The acceptance test `ln u < ln a` is decided exactly, but the validator runs
/// only when its answer can change the decision: a proposal that would be rejected even with
/// the valid-plan bonus is rejected without validating it.
///
/// `proposal` is the chain's scratch plan: the move writes into it, and on acceptance it is
/// swapped with the current plan, so a step allocates nothing. `checker` tracks the current
/// plan, to validate proposals from the first step they change.
///
/// `beta` tempers the target to `π^β` (1 for the posterior itself; parallel tempering's hotter
/// chains use less): the log density difference is scaled by it, the proposal ratio is not.
#[allow(clippy::too_many_arguments)]
pub fn mh_step(
    state: &mut ChainState,
    proposal: &mut PlanState,
    mv: &dyn Move,
    model: &Model,
    checker: &mut PlanChecker,
    log_lik: &mut dyn FnMut(&PlanState) -> f64,
    beta: f64,
    rng: &mut impl Rng,
) -> StepOutcome {
    let Some(ratio) = mv.propose(&state.plan, proposal, &mut *rng as &mut dyn rand::RngCore) else {
        return StepOutcome::Stayed;
    };
    if ratio.log_reverse == f64::NEG_INFINITY {
        return StepOutcome::Rejected; // no move leads back: detailed balance forbids it
    }
    let new_lik = log_lik(proposal);
    if new_lik == f64::NEG_INFINITY {
        return StepOutcome::Rejected;
    }
    let log_u = rng.random::<f64>().ln();
    let base = beta * (new_lik - state.log_lik - model.log_prior(state.valid)) + ratio.log_reverse - ratio.log_forward;
    if log_u >= base + beta * model.log_prior(true).max(model.log_prior(false)) {
        return StepOutcome::Rejected;
    }
    let valid = checker.check_proposal(&state.plan, proposal);
    if log_u < base + beta * model.log_prior(valid) {
        std::mem::swap(&mut state.plan, proposal);
        state.log_lik = new_lik;
        state.valid = valid;
        checker.accept();
        StepOutcome::Accepted
    } else {
        StepOutcome::Rejected
    }
}

/// `ln` of the probability of accepting an exchange of states between two tempered chains —
/// one at inverse temperature `beta_a` holding a plan of log density `ld_a`, one at `beta_b`
/// holding `ld_b` — under the product target `π(a)^β_a π(b)^β_b`: `min(0, (β_a − β_b)(ld_b − ld_a))`.
pub fn swap_log_acceptance(beta_a: f64, ld_a: f64, beta_b: f64, ld_b: f64) -> f64 {
    ((beta_a - beta_b) * (ld_b - ld_a)).min(0.0)
}
