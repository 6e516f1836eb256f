//! The Metropolis-Hastings kernel: given a move's proposal and the model's score, accept or
//! reject. The chain state caches its log likelihood and validity, so a step scores only the
//! proposed plan. Two kernels: [`mh_step`], the plain one (the paper's sampler's), and
//! [`mh_step_screened`], a delayed-acceptance one that asks for the dialogue's likelihood only
//! of proposals the prior lets through.

use rand::Rng;

use crate::model::{Model, PlanChecker};
use crate::moves::{Move, Ratio};
use crate::plan_state::PlanState;

/// A chain's current plan with its cached scores.
#[derive(Debug, Clone)]
pub struct ChainState {
    pub plan: PlanState,
    /// Log likelihood under the chain's target (marginal, or conditional on latents), the
    /// model's plan-shape prior included where the target has it ([`Model::log_marginal`]).
    pub log_lik: f64,
    /// The part of `log_lik` the plan alone decides, without the dialogue: the shape prior
    /// ([`Model::log_shape_prior`]) in a marginal chain, 0 in the paper's.
    pub log_shape: f64,
    pub valid: bool,
}

impl ChainState {
    /// A chain at `plan`, with no shape prior in its target; the checker starts tracking it.
    pub fn new(plan: PlanState, log_lik: f64, checker: &mut PlanChecker) -> Self {
        Self::with_shape(plan, log_lik, 0.0, checker)
    }

    /// A chain at `plan` whose `log_lik` includes the shape prior `log_shape`.
    pub fn with_shape(plan: PlanState, log_lik: f64, log_shape: f64, checker: &mut PlanChecker) -> Self {
        let valid = checker.set_current(&plan);
        ChainState { plan, log_lik, log_shape, valid }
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
    /// Rejected on the prior alone, before the dialogue's likelihood was computed
    /// ([`mh_step_screened`]).
    Screened,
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
    let ratio = match propose(state, proposal, mv, rng) {
        Ok(ratio) => ratio,
        Err(outcome) => return outcome,
    };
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
        let log_shape = state.log_shape;
        accept(state, proposal, new_lik, log_shape, valid, checker)
    } else {
        StepOutcome::Rejected
    }
}

/// Has `mv` write its proposal into `proposal`, and gives its ratio — or what the step comes
/// to without one: `Stayed` when the move does not apply, `Rejected` when no move leads back,
/// which detailed balance forbids.
fn propose(state: &ChainState, proposal: &mut PlanState, mv: &dyn Move, rng: &mut impl Rng) -> Result<Ratio, StepOutcome> {
    let Some(ratio) = mv.propose(&state.plan, proposal, &mut *rng as &mut dyn rand::RngCore) else {
        return Err(StepOutcome::Stayed);
    };
    if ratio.log_reverse == f64::NEG_INFINITY {
        return Err(StepOutcome::Rejected);
    }
    Ok(ratio)
}

/// Moves the chain to the proposal it accepted, with the proposal's scores; the old plan
/// becomes the scratch plan.
fn accept(state: &mut ChainState, proposal: &mut PlanState, log_lik: f64, log_shape: f64, valid: bool, checker: &mut PlanChecker) -> StepOutcome {
    std::mem::swap(&mut state.plan, proposal);
    state.log_lik = log_lik;
    state.log_shape = log_shape;
    state.valid = valid;
    checker.accept();
    StepOutcome::Accepted
}

/// One delayed-acceptance MH step (Christen and Fox, 2005), for a target that splits into the
/// prior — validity and the plan-shape prior, which the plan alone decides and which cost a
/// fraction of a likelihood — and the dialogue's likelihood. Stage one accepts with
/// `a₁ = min(1, (prior ratio)^β · proposal ratio)`, stage two with `a₂ = min(1, (likelihood
/// ratio)^β)`; the step accepts with `a₁·a₂`, which keeps detailed balance with respect to
/// `π^β`: `π(x) q(y|x) a₁ a₂ = min(prior(x) q(y|x), prior(y) q(x|y)) · min(L(x), L(y))^β`
/// (at `β = 1`; likewise tempered) is symmetric in `x` and `y`. One uniform decides both
/// stages (`ln u < ln a₁ + ln a₂`), so a proposal with `ln u ≥ ln a₁` is rejected without its
/// likelihood ([`StepOutcome::Screened`]): most of a chain's proposals break validity or
/// the schedule, and they never reach the dynamic programme. The price is acceptance: `a₁·a₂`
/// is never above the plain step's `min(1, prior ratio · likelihood ratio · proposal ratio)`,
/// and below it where the prior and the likelihood pull opposite ways.
///
/// As in [`mh_step`], the validator runs only when its verdict can change the decision, and
/// `proposal` is the chain's scratch plan. `log_shape` scores the shape prior, or says it is
/// at most the floor it is given ([`Model::log_shape_prior_above`]), and `log_dialogue` the
/// rest; the chain's `log_lik` is their sum, as [`Model::log_marginal`]. `beta` is in
/// `(0, 1]` (`inferd` refuses any other `--hottest`): stage one divides by it.
#[allow(clippy::too_many_arguments)]
pub fn mh_step_screened(
    state: &mut ChainState,
    proposal: &mut PlanState,
    mv: &dyn Move,
    model: &Model,
    checker: &mut PlanChecker,
    log_shape: &mut dyn FnMut(&PlanState, f64) -> Option<f64>,
    log_dialogue: &mut dyn FnMut(&PlanState) -> f64,
    beta: f64,
    rng: &mut impl Rng,
) -> StepOutcome {
    let ratio = match propose(state, proposal, mv, rng) {
        Ok(ratio) => ratio,
        Err(outcome) => return outcome,
    };
    debug_assert!(beta > 0.0, "an inverse temperature is positive, not {beta}");
    let log_u = rng.random::<f64>().ln();
    // Stage one, on the prior. `ln u < 0`, so `ln u < ln a₁` is `ln u < stage_one`. Even as a
    // valid plan the proposal fails it unless its shape prior is above `floor`, and then it is
    // rejected without validating it, and without counting the rest of its shape prior once
    // what is counted has fallen to the floor.
    let log_ratio = ratio.log_reverse - ratio.log_forward;
    let most_prior = model.log_prior(true).max(model.log_prior(false));
    let floor = (log_u - log_ratio) / beta + state.log_shape + model.log_prior(state.valid) - most_prior;
    let Some(shape) = log_shape(proposal, floor) else {
        return StepOutcome::Screened;
    };
    let base = beta * (shape - state.log_shape - model.log_prior(state.valid)) + log_ratio;
    let valid = checker.check_proposal(&state.plan, proposal);
    let stage_one = base + beta * model.log_prior(valid);
    if log_u >= stage_one {
        return StepOutcome::Screened;
    }
    // Stage two, on the dialogue.
    let dialogue = log_dialogue(proposal);
    if dialogue == f64::NEG_INFINITY {
        return StepOutcome::Rejected;
    }
    let stage_two = (beta * (dialogue - (state.log_lik - state.log_shape))).min(0.0);
    if log_u < stage_one.min(0.0) + stage_two {
        accept(state, proposal, dialogue + shape, shape, valid, checker)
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
