//! The generative model of the seed paper (Kim, Chacha & Shah 2013), exactly as written.
//!
//! **Plan.** An ordered tuple of non-empty sets of predicates drawn from the *universe* `U`:
//! every grounded predicate mentioned in the dialogue, plus every grounding of a wildcard
//! mention (`ST(m,B)` could be either medical crew). Step `j` holds `S_j` predicates; the plan
//! holds `T = Σ_j S_j`; `N = |U|`.
//!
//! **Prior.** `p(plan) ∝ e^α` if the validator accepts the plan under the mission's domain
//! and problem, else `1`. Under the No-PDDL condition the prior is uniform.
//!
//! **Utterances.** Utterance `t` mentions predicates `p_t^1 … p_t^{N_t}`, in sets whose order
//! gives the relative order `s'_t`. Each mention has a latent absolute step `s_t^n`:
//!
//! ```text
//! p(s_t^n = j | plan)            = S_j / T
//! p(p_t^n = x | plan, s_t^n = j) = w_p · [x ∈ step j] / S_j  +  (1 − w_p) / N
//! p(s'_t | s_t)                  ∝ e^β  if s'_t = f(s_t),  else 1
//! ```
//!
//! where `f` maps absolute steps to their dense ranking (`(5,7,2) ↦ (2,3,1)`). A wildcard
//! mention is the event "one of its groundings": its probability sums over the groundings `G`,
//! `w_p · |G ∩ step j| / S_j + (1 − w_p)·|G| / N`. The number of dense rankings of `N_t`
//! mentions does not depend on `s_t`, so the normaliser of `p(s'_t | s_t)` is a constant.
//!
//! Writing `q_n(j) = p(s_t^n = j | plan) · p(p_t^n | plan, s_t^n = j)
//!               = κ_n · S_j + (w_p / T) · m_{n,j}` with `κ_n = (1 − w_p)·|G_n| / (N·T)` and
//! `m_{n,j}` the number of the mention's groundings in step `j`:
//!
//! - the **paper sampler** keeps the `s_t^n` and, given them, scores a plan by
//!   `log p(plan) + Σ_{t,n} log q_n(s_t^n)` ([`Model::log_conditional`]);
//! - the **marginal sampler** sums them out exactly. Per utterance,
//!   `Σ_{s_t} p(s'_t|s_t) Π_n q_n(s_t^n) = Π_n Σ_j q_n(j) + (e^β − 1) · D_t` where `D_t` sums
//!   `Π_n q_n(s_t^n)` over the assignments consistent with the utterance's order — every
//!   mention of its `r`-th set at one step `a_r`, with `a_1 < … < a_k`. That sum is a dynamic
//!   programme over steps, `O(k·K)` ([`Model::log_marginal`]).

use std::collections::HashMap;
use std::sync::Arc;

use mission::{AliasUse, Mission, ResolveError};
use protocol::{Plan, Predicate, Utterance};
use rustc_hash::{FxHashMap, FxHasher};
use std::hash::{Hash, Hasher};
use validator::{ActionCall, ActionId, GroundTask, Scratch, Task};

use crate::plan_state::PlanState;

/// The model's constants; the paper's values are the defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    /// Probability that a mention comes from its own step rather than anywhere in the plan.
    pub w_p: f64,
    /// Log prior weight of a valid plan.
    pub alpha: f64,
    /// Log weight of an utterance's order agreeing with the plan.
    pub beta: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params { w_p: 0.8, alpha: 10.0, beta: 5.0 }
    }
}

/// What the prior validates against.
#[derive(Debug, Clone)]
pub enum Prior {
    /// `e^α` for plans the task accepts.
    Pddl(Task),
    /// Every plan equally likely (the paper's "No PDDL").
    Uniform,
}

/// One mention of an utterance: the universe elements it may stand for (one, unless it is a
/// wildcard).
#[derive(Debug, Clone, PartialEq)]
pub struct Mention {
    pub elements: Vec<u32>,
}

/// An utterance as the model sees it: its sets, in order, of mentions.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    pub levels: Vec<Vec<Mention>>,
}

impl Observation {
    pub fn mentions(&self) -> impl Iterator<Item = &Mention> {
        self.levels.iter().flatten()
    }

    pub fn len(&self) -> usize {
        self.levels.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The model of one mission's dialogue: the universe, the utterances, the prior.
#[derive(Debug, Clone)]
pub struct Model {
    params: Params,
    mission: Arc<Mission>,
    prior: Prior,
    universe: Vec<ActionCall>,
    index: HashMap<ActionCall, u32>,
    observations: Vec<Observation>,
    aliases: AliasUse,
    /// The largest number of mentions in one set of one utterance.
    max_level: usize,
}

impl Model {
    pub fn new(mission: Arc<Mission>, prior: Prior, params: Params) -> Model {
        Model {
            params,
            mission,
            prior,
            universe: Vec::new(),
            index: HashMap::new(),
            observations: Vec::new(),
            aliases: AliasUse::default(),
            max_level: 0,
        }
    }

    /// Adds an utterance: its predicates are resolved through the mission (the universe may
    /// grow). On error nothing changes.
    pub fn add_utterance(&mut self, u: &Utterance) -> Result<(), ResolveError> {
        let mut resolved = Vec::with_capacity(u.steps().len());
        for step in u.steps() {
            let mut level = Vec::with_capacity(step.len());
            for p in step {
                level.push(self.mission.resolve(p)?);
            }
            resolved.push(level);
        }
        let mut levels = Vec::with_capacity(resolved.len());
        for level in resolved {
            let mut mentions = Vec::with_capacity(level.len());
            for calls in level {
                let elements = calls.into_iter().map(|c| self.element(c)).collect();
                mentions.push(Mention { elements });
            }
            self.max_level = self.max_level.max(mentions.len());
            levels.push(mentions);
        }
        for p in u.steps().iter().flatten() {
            self.mission.note_aliases(p, &mut self.aliases);
        }
        self.observations.push(Observation { levels });
        Ok(())
    }

    fn element(&mut self, call: ActionCall) -> u32 {
        if let Some(&i) = self.index.get(&call) {
            return i;
        }
        let i = self.universe.len() as u32;
        self.index.insert(call.clone(), i);
        self.universe.push(call);
        i
    }

    pub fn params(&self) -> Params {
        self.params
    }

    pub fn mission(&self) -> &Arc<Mission> {
        &self.mission
    }

    pub fn prior(&self) -> &Prior {
        &self.prior
    }

    pub fn universe(&self) -> &[ActionCall] {
        &self.universe
    }

    pub fn universe_len(&self) -> usize {
        self.universe.len()
    }

    pub fn element_of(&self, call: &ActionCall) -> Option<usize> {
        self.index.get(call).map(|&i| i as usize)
    }

    pub fn observations(&self) -> &[Observation] {
        &self.observations
    }

    /// An element in the dialogue's own notation.
    pub fn notation(&self, x: usize) -> Predicate {
        self.mission.notation(&self.universe[x], &self.aliases)
    }

    /// A sampler plan in the paper's notation.
    pub fn to_plan(&self, plan: &PlanState) -> Plan {
        Plan::new(plan.steps().map(|s| s.into_iter().map(|x| self.notation(x)).collect()).collect())
    }

    /// A sampler plan as PDDL actions, step by step.
    pub fn to_actions(&self, plan: &PlanState) -> Vec<Vec<ActionCall>> {
        plan.steps().map(|s| s.into_iter().map(|x| self.universe[x].clone()).collect()).collect()
    }

    /// A notation plan as a sampler plan, if every predicate is concrete and in the universe.
    pub fn from_plan(&self, plan: &Plan) -> Result<PlanState, String> {
        let mut steps = Vec::new();
        for step in plan.steps() {
            let mut s = Vec::new();
            for p in step {
                let calls = self.mission.resolve(p).map_err(|e| e.to_string())?;
                let [call] = calls.as_slice() else {
                    return Err(format!("{p} stands for several actions; a plan names one"));
                };
                let x = self.element_of(call).ok_or_else(|| format!("{p} was never discussed"))?;
                s.push(x);
            }
            if !s.is_empty() {
                steps.push(s);
            }
        }
        Ok(PlanState::from_steps(self.universe_len(), &steps))
    }

    /// `log p(plan)` up to a constant: `α` if valid (or uniform prior), else 0.
    pub fn log_prior(&self, valid: bool) -> f64 {
        match (&self.prior, valid) {
            (Prior::Uniform, _) => 0.0,
            (Prior::Pddl(_), true) => self.params.alpha,
            (Prior::Pddl(_), false) => 0.0,
        }
    }

    /// `log Π_t Σ_{s_t} p(s_t, p_t, s'_t | plan)`, up to the constant normalisers of
    /// `p(s'_t | s_t)`: the plan's marginal log likelihood. `-∞` for the empty plan.
    pub fn log_marginal(&self, plan: &PlanState, buf: &mut LikelihoodBuf) -> f64 {
        if self.observations.is_empty() {
            return 0.0;
        }
        let t = plan.len();
        if t == 0 {
            return f64::NEG_INFINITY;
        }
        let k = plan.num_steps();
        let (w, n) = (self.params.w_p, self.universe.len() as f64);
        let t_f = t as f64;
        let w_t = w / t_f;
        let noise = (1.0 - w) / (n * t_f);
        let e_beta_1 = self.params.beta.exp() - 1.0;
        buf.prepare(plan, self.max_level);
        let mut total = 0.0;
        let mut product = 1.0;
        for obs in &self.observations {
            // Π_n Σ_j q_n(j): the mentions sampled independently of the utterance's order.
            let mut independent = 1.0;
            for m in obs.mentions() {
                let c = m.elements.len() as f64;
                let in_plan = m.elements.iter().filter(|&&x| plan.step_of(x as usize).is_some()).count() as f64;
                independent *= noise * c * t_f + w_t * in_plan;
            }
            // D_t: the assignments that keep the utterance's order, by dynamic programming.
            let levels = obs.levels.len();
            let consistent = if levels > k {
                0.0
            } else {
                buf.ordered_sum(obs, plan, noise, w_t)
            };
            product *= independent + e_beta_1 * consistent;
            // Keep the running product inside f64's range without a log per utterance.
            if !(1e-250..=1e250).contains(&product) {
                total += product.ln();
                product = 1.0;
            }
        }
        total + product.ln()
    }

    /// `Σ_{t,n} log q_n(s_t^n)`: the plan's log likelihood given the latent steps (the paper
    /// sampler's target, with the prior added by the caller). `-∞` if a latent step does
    /// not exist in the plan.
    pub fn log_conditional(&self, plan: &PlanState, latents: &Latents) -> f64 {
        let t = plan.len();
        if t == 0 {
            return if self.observations.is_empty() { 0.0 } else { f64::NEG_INFINITY };
        }
        let k = plan.num_steps();
        let (w, n) = (self.params.w_p, self.universe.len() as f64);
        let w_t = w / t as f64;
        let noise = (1.0 - w) / (n * t as f64);
        let mut total = 0.0;
        let mut product = 1.0;
        for (obs, steps) in self.observations.iter().zip(&latents.steps) {
            for (m, &j) in obs.mentions().zip(steps) {
                let j = j as usize;
                if j >= k {
                    return f64::NEG_INFINITY;
                }
                product *= q(m, plan, j, noise, w_t);
            }
            if !(1e-250..=1e250).contains(&product) {
                total += product.ln();
                product = 1.0;
            }
        }
        total + product.ln()
    }
}

/// `q_n(j) = κ_n S_j + (w_p/T)·m_{n,j}`.
#[inline]
pub(crate) fn q(m: &Mention, plan: &PlanState, j: usize, noise: f64, w_t: f64) -> f64 {
    let c = m.elements.len() as f64;
    let here = m.elements.iter().filter(|&&x| plan.step_of(x as usize) == Some(j)).count() as f64;
    noise * c * plan.size(j) as f64 + w_t * here
}

/// The latent absolute steps `s_t^n` of every mention (the paper sampler's other variable).
#[derive(Debug, Clone, PartialEq)]
pub struct Latents {
    pub steps: Vec<Vec<u16>>,
}

/// Reusable buffers for [`Model::log_marginal`].
#[derive(Debug, Clone, Default)]
pub struct LikelihoodBuf {
    /// `pow[e * K + j] = S_j^e`.
    pow: Vec<f64>,
    k: usize,
    row: Vec<f64>,
    prev: Vec<f64>,
    touched: Vec<usize>,
}

impl LikelihoodBuf {
    fn prepare(&mut self, plan: &PlanState, max_level: usize) {
        let k = plan.num_steps();
        self.k = k;
        self.pow.clear();
        self.pow.resize((max_level + 1) * k, 1.0);
        for j in 0..k {
            let s = plan.size(j) as f64;
            for e in 1..=max_level {
                self.pow[e * k + j] = self.pow[(e - 1) * k + j] * s;
            }
        }
        self.row.resize(k, 0.0);
        self.prev.resize(k, 0.0);
    }

    /// `Σ_{a_1 < … < a_k} Π_r Π_{n ∈ level r} q_n(a_r)`.
    fn ordered_sum(&mut self, obs: &Observation, plan: &PlanState, noise: f64, w_t: f64) -> f64 {
        let k = self.k;
        for (r, level) in obs.levels.iter().enumerate() {
            // Q_r(j) = Π_n q_n(j): at steps holding none of the level's elements every
            // q_n(j) is κ_n·S_j, so Q_r(j) = (Π_n κ_n)·S_j^{|level|}.
            let mut base = 1.0;
            for m in level {
                base *= noise * m.elements.len() as f64;
            }
            let e = level.len();
            for j in 0..k {
                self.row[j] = base * self.pow[e * k + j];
            }
            self.touched.clear();
            for m in level {
                for &x in &m.elements {
                    if let Some(j) = plan.step_of(x as usize) {
                        if !self.touched.contains(&j) {
                            self.touched.push(j);
                        }
                    }
                }
            }
            for &j in &self.touched {
                self.row[j] = level.iter().map(|m| q(m, plan, j, noise, w_t)).product();
            }
            if r == 0 {
                std::mem::swap(&mut self.row, &mut self.prev);
            } else {
                // F_r(j) = Q_r(j) · Σ_{j' < j} F_{r-1}(j')
                let mut prefix = 0.0;
                for j in 0..k {
                    let f_prev = self.prev[j];
                    self.prev[j] = self.row[j] * prefix;
                    prefix += f_prev;
                }
            }
        }
        self.prev[..k].iter().sum()
    }
}

/// Validity of sampler plans under a task, with a cache: chains revisit plans often, and a
/// validation costs more than a likelihood.
#[derive(Debug, Clone)]
pub struct PlanChecker {
    ground: Option<GroundTask>,
    /// The ground action of each universe element; `None` if the task cannot apply it (an
    /// object the degraded problem lacks, say), which makes any plan holding it invalid.
    ids: Vec<Option<ActionId>>,
    scratch: Scratch,
    flat: Vec<ActionId>,
    bounds: Vec<usize>,
    cache: FxHashMap<u64, bool>,
    pub hits: u64,
    pub misses: u64,
}

/// The cache is cleared when it grows past this many plans, bounding memory.
const CACHE_LIMIT: usize = 1 << 20;

impl PlanChecker {
    pub fn new(model: &Model) -> PlanChecker {
        let ground = match model.prior() {
            Prior::Pddl(task) => Some(task.ground()),
            Prior::Uniform => None,
        };
        let mut c = PlanChecker {
            ground,
            ids: Vec::new(),
            scratch: Scratch::new(),
            flat: Vec::new(),
            bounds: Vec::new(),
            cache: FxHashMap::default(),
            hits: 0,
            misses: 0,
        };
        c.sync(model);
        c
    }

    /// Grounds universe elements added since the last call.
    pub fn sync(&mut self, model: &Model) {
        let Some(ground) = &mut self.ground else { return };
        if self.ids.len() == model.universe_len() {
            return;
        }
        for call in &model.universe()[self.ids.len()..] {
            self.ids.push(ground.action(call).ok());
        }
        self.cache.clear();
    }

    /// Whether the validator accepts the plan (always true with a uniform prior).
    pub fn is_valid(&mut self, plan: &PlanState) -> bool {
        let Some(ground) = &self.ground else { return true };
        let mut h = FxHasher::default();
        plan.hash(&mut h);
        let key = h.finish();
        if let Some(&v) = self.cache.get(&key) {
            self.hits += 1;
            return v;
        }
        self.misses += 1;
        let valid = Self::check(ground, &self.ids, plan, &mut self.flat, &mut self.bounds, &mut self.scratch);
        if self.cache.len() >= CACHE_LIMIT {
            self.cache.clear();
        }
        self.cache.insert(key, valid);
        valid
    }

    fn check(
        ground: &GroundTask,
        ids: &[Option<ActionId>],
        plan: &PlanState,
        flat: &mut Vec<ActionId>,
        bounds: &mut Vec<usize>,
        scratch: &mut Scratch,
    ) -> bool {
        // Counting sort of the elements into their steps, in universe order.
        let k = plan.num_steps();
        bounds.clear();
        bounds.push(0);
        for j in 0..k {
            let last = bounds[j];
            bounds.push(last + plan.size(j));
        }
        flat.clear();
        flat.resize(plan.len(), ActionId::default());
        let mut fill: [usize; 64] = [0; 64];
        let mut fill_vec;
        let fill: &mut [usize] = if k <= 64 {
            fill[..k].copy_from_slice(&bounds[..k]);
            &mut fill[..k]
        } else {
            fill_vec = bounds[..k].to_vec();
            &mut fill_vec
        };
        for (x, &s) in plan.raw_steps().iter().enumerate() {
            if s >= 0 {
                let Some(id) = ids[x] else { return false };
                flat[fill[s as usize]] = id;
                fill[s as usize] += 1;
            }
        }
        ground.check_steps((0..k).map(|j| &flat[bounds[j]..bounds[j + 1]]), scratch)
    }

    /// The validator's report on a plan, for people.
    pub fn report(&self, model: &Model, plan: &PlanState) -> Option<protocol::ValidationReport> {
        let ground = self.ground.clone()?;
        let mut ground = ground;
        Some(ground.validate_steps(&validator::StepPlan { steps: model.to_actions(plan) }))
    }
}
