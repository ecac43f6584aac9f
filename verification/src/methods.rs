//! The time-stepping and contact methods compared over the same model (issue 6,
//! item 1): how each one is set on a scene file, and the per-example settings of the
//! comparison (penalty scale, Courant scale, stability window).

use pqcontact::error::Result;
use pqcontact::fem::element::MassKind;
use pqcontact::scene::{ChatterRemedy, Scene, SceneFile, TimeMethod};
use pqcontact::time::explicit::CentralDifference;
use serde::Serialize;

/// One compared method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// PQP with plain trapezoidal Newmark (docs/method.md sections 3-4).
    PqpPlain,
    /// PQP with the contact nodes' mass moved to their neighbours (section 8).
    PqpMassRedistribution,
    /// PQP with contact-stabilised Newmark (Deuflhard, Krause, Ertel 2008).
    PqpContactStabilized,
    /// PQP with numerical dissipation: Newmark gamma = 0.6, beta = (gamma + 1/2)^2 / 4.
    PqpDissipative,
    /// Implicit trapezoidal Newmark with penalty springs (docs/penalty.md).
    Penalty,
    /// Explicit central differences with penalty contact (src/time/explicit.rs).
    CentralDifference,
    /// Moreau-Jean velocity impulses, theta = 1/2, e = 0 (src/time/moreau_jean.rs).
    MoreauJean,
    /// PQP with generalized-alpha, rho_inf = 0.9, and mass redistribution
    /// (docs/method.md section 5.14): little dissipation.
    #[serde(rename = "pqp_generalized_alpha_0_9")]
    PqpGeneralizedAlpha09,
    /// PQP with generalized-alpha, rho_inf = 0.5, and mass redistribution: strong
    /// high-frequency dissipation.
    #[serde(rename = "pqp_generalized_alpha_0_5")]
    PqpGeneralizedAlpha05,
    /// The nonsmooth generalized-alpha scheme, rho_inf = 0.9, e = 0, no remedy
    /// (docs/method.md section 5.15).
    #[serde(rename = "nonsmooth_generalized_alpha_0_9")]
    NonsmoothGeneralizedAlpha09,
    /// The nonsmooth generalized-alpha scheme, rho_inf = 0.5, e = 0, no remedy.
    #[serde(rename = "nonsmooth_generalized_alpha_0_5")]
    NonsmoothGeneralizedAlpha05,
}

/// Newmark gamma of [`Method::PqpDissipative`].
pub const DISSIPATIVE_GAMMA: f64 = 0.6;

impl Method {
    pub const ALL: [Method; 11] = [
        Method::PqpPlain,
        Method::PqpMassRedistribution,
        Method::PqpContactStabilized,
        Method::PqpDissipative,
        Method::Penalty,
        Method::CentralDifference,
        Method::MoreauJean,
        Method::PqpGeneralizedAlpha09,
        Method::PqpGeneralizedAlpha05,
        Method::NonsmoothGeneralizedAlpha09,
        Method::NonsmoothGeneralizedAlpha05,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Method::PqpPlain => "PQP, plain Newmark",
            Method::PqpMassRedistribution => "PQP, mass redistribution",
            Method::PqpContactStabilized => "PQP, contact-stabilised Newmark",
            Method::PqpDissipative => "PQP, Newmark gamma = 0.6",
            Method::Penalty => "implicit penalty (trapezoidal)",
            Method::CentralDifference => "central differences + penalty",
            Method::MoreauJean => "Moreau-Jean (theta = 1/2, e = 0)",
            Method::PqpGeneralizedAlpha09 => {
                "PQP, generalized-alpha rho = 0.9, mass redistribution"
            }
            Method::PqpGeneralizedAlpha05 => {
                "PQP, generalized-alpha rho = 0.5, mass redistribution"
            }
            Method::NonsmoothGeneralizedAlpha09 => "nonsmooth generalized-alpha rho = 0.9, e = 0",
            Method::NonsmoothGeneralizedAlpha05 => "nonsmooth generalized-alpha rho = 0.5, e = 0",
        }
    }

    /// generalized-alpha's rho_inf for its methods (the nonsmooth scheme's too), `None`
    /// for the others.
    pub fn rho_inf(self) -> Option<f64> {
        match self {
            Method::PqpGeneralizedAlpha09 | Method::NonsmoothGeneralizedAlpha09 => Some(0.9),
            Method::PqpGeneralizedAlpha05 | Method::NonsmoothGeneralizedAlpha05 => Some(0.5),
            _ => None,
        }
    }

    /// Whether the method takes a penalty stiffness.
    pub fn uses_penalty(self) -> bool {
        matches!(self, Method::Penalty | Method::CentralDifference)
    }

    /// Whether the method is explicit (conditionally stable).
    pub fn is_explicit(self) -> bool {
        self == Method::CentralDifference
    }

    /// `raw` set to this method, with penalty stiffness `eps` for the penalty
    /// methods. Central differences also get a lumped mass on every element (they
    /// need a diagonal one); every other setting of the scene is kept.
    pub fn apply(self, raw: &SceneFile, eps: f64) -> SceneFile {
        let mut r = raw.clone();
        let cm = &mut r.contact_method;
        cm.set_penalty(self.uses_penalty().then_some(eps));
        cm.remedy = match self {
            Method::PqpMassRedistribution
            | Method::PqpGeneralizedAlpha09
            | Method::PqpGeneralizedAlpha05 => ChatterRemedy::MassRedistribution,
            Method::PqpContactStabilized => ChatterRemedy::ContactStabilized,
            _ => ChatterRemedy::None,
        };
        (r.time.beta, r.time.gamma) = (0.25, 0.5);
        if self == Method::PqpDissipative {
            r.time.gamma = DISSIPATIVE_GAMMA;
            r.time.beta = (DISSIPATIVE_GAMMA + 0.5).powi(2) / 4.0;
        }
        r.time.method = match self {
            Method::CentralDifference => TimeMethod::CentralDifference,
            Method::MoreauJean => TimeMethod::MoreauJean,
            Method::PqpGeneralizedAlpha09 | Method::PqpGeneralizedAlpha05 => {
                TimeMethod::GeneralizedAlpha
            }
            Method::NonsmoothGeneralizedAlpha09 | Method::NonsmoothGeneralizedAlpha05 => {
                TimeMethod::NonsmoothGeneralizedAlpha
            }
            _ => TimeMethod::Newmark,
        };
        (r.time.rho_inf, r.time.alpha_m, r.time.alpha_f) = (self.rho_inf(), None, None);
        if self.is_explicit() {
            lump(&mut r);
        }
        r
    }

    /// Central differences with the scene's own mass and remedy, if that differs from
    /// [`Method::apply`]'s: the variant the comparison checks and reports as not
    /// runnable when the scene builder or the method refuses it.
    pub fn as_shipped(self, raw: &SceneFile, eps: f64) -> Option<SceneFile> {
        if !self.is_explicit() {
            return None;
        }
        let mut r = self.apply(raw, eps);
        r.contact_method.remedy = raw.contact_method.remedy;
        for (b, s) in r.bars.iter_mut().zip(&raw.bars) {
            b.mass = s.mass;
        }
        for (f, s) in r.frames.iter_mut().zip(&raw.frames) {
            f.mass = s.mass;
        }
        for (b, s) in r.blocks.iter_mut().zip(&raw.blocks) {
            b.mass = s.mass;
        }
        let differs = r.contact_method.remedy != ChatterRemedy::None
            || r.bars.iter().any(|b| b.mass != MassKind::Lumped)
            || r.frames.iter().any(|f| f.mass != MassKind::Lumped)
            || r.blocks.iter().any(|b| b.mass != MassKind::Lumped);
        differs.then_some(r)
    }
}

/// Every element's mass lumped.
fn lump(r: &mut SceneFile) {
    r.bars.iter_mut().for_each(|b| b.mass = MassKind::Lumped);
    r.frames.iter_mut().for_each(|f| f.mass = MassKind::Lumped);
    r.blocks.iter_mut().for_each(|b| b.mass = MassKind::Lumped);
}

/// The comparison's settings for one paper example.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Setting {
    /// Shipped scene (`scenes/<scene>.toml`).
    pub scene: &'static str,
    /// Reference contact stiffness k_ref: the penalty factor f gives eps = f k_ref.
    pub stiffness: f64,
    /// What k_ref is.
    pub stiffness_is: &'static str,
    /// The stability runs cover t in [0, window].
    pub window: f64,
    /// Stability runs that would take more steps are not run (reported as such).
    pub max_steps: usize,
}

/// The two-bar impact: k_ref = EA/h of the paper's mesh (100 x 1 / 0.25); the
/// whole impact and release in 0.4.
pub const BARS: Setting = Setting {
    scene: "bar_impact",
    stiffness: 400.0,
    stiffness_is: "EA/h of the paper's mesh",
    window: 0.4,
    max_steps: 40_000,
};

/// The H structure: k_ref = the bumper spring k1 = 175.8 lb/in; the first impact
/// (t = 0.05 s) in 0.06 s.
pub const H_STRUCTURE: Setting = Setting {
    scene: "h_structure_4hz",
    stiffness: 175.8,
    stiffness_is: "the bumper spring k1",
    window: 0.06,
    max_steps: 40_000,
};

/// The punch with friction: k_ref = E t (1000 x 1), the stiffness scale of a node of
/// the square Q4 mesh; the whole run, 0.03.
pub const PUNCH: Setting = Setting {
    scene: "punch_friction",
    stiffness: 1000.0,
    stiffness_is: "E t, the nodal stiffness scale of the square Q4 mesh",
    window: 0.03,
    max_steps: 40_000,
};

/// Estimated critical time step 2/omega_max of central differences on `raw` with
/// penalty `eps` (every contact closed; [`CentralDifference::critical_time_step`]).
pub fn critical_time_step(raw: &SceneFile, file: &str, eps: f64) -> Result<f64> {
    let r = Method::CentralDifference.apply(raw, eps);
    let scene = Scene::from_raw(r, file, "critical")?;
    Ok(CentralDifference::new(scene.model, scene.dt, Some(eps))?.critical_time_step())
}

/// The Courant scale: the contact-free, undamped explicit limit 2/omega_max of the
/// lumped model (penalty 1e-9 k_ref, damping and dashpots left out). For the bars
/// it is h/c, so dt over it is c dt/h.
pub fn courant_step(raw: &SceneFile, file: &str, setting: &Setting) -> Result<f64> {
    let mut r = raw.clone();
    r.frames.iter_mut().for_each(|f| f.stiffness_damping = 0.0);
    r.damping.rayleigh_alpha = 0.0;
    r.damping.rayleigh_beta = 0.0;
    r.dashpots.clear();
    critical_time_step(&r, file, 1e-9 * setting.stiffness)
}
