//! The projective dynamics options (`--scheme`, `--global-solve`,
//! `--iterations`, `--acceleration`), parsed and checked against the scene.

use hooke::{GlobalSolve, IntegratorKind, ProjectiveSettings, Real, Scheme};

use crate::error::CliError;

/// The projective options (`--scheme`, `--global-solve`, `--iterations`, `--acceleration`).
#[derive(Clone, Debug, Default)]
pub struct ProjectiveArgs<'a> {
    pub scheme: Option<&'a str>,
    pub global_solve: Option<&'a str>,
    pub iterations: Option<u32>,
    pub acceleration: Option<&'a str>,
}

/// Most local/global iterations per step accepted.
pub const MAX_ITERATIONS: u32 = 100_000;

impl ProjectiveArgs<'_> {
    /// The settings they give, checked (defaults: [`ProjectiveSettings::DEFAULT`]).
    pub fn settings(&self) -> Result<ProjectiveSettings, CliError> {
        let mut p = ProjectiveSettings::DEFAULT;
        if let Some(s) = self.scheme {
            p.scheme = Scheme::parse(s).ok_or_else(|| {
                let names: Vec<_> = Scheme::ALL.iter().map(|k| k.name()).collect();
                CliError::option("--scheme", format!("{s}: expected one of {}", names.join(", ")))
            })?;
        }
        if let Some(s) = self.global_solve {
            p.solve = GlobalSolve::parse(s).ok_or_else(|| {
                let names: Vec<_> = GlobalSolve::ALL.iter().map(|k| k.name()).collect();
                CliError::option("--global-solve", format!("{s}: expected one of {}", names.join(", ")))
            })?;
        }
        if let Some(n) = self.iterations {
            if !(1..=MAX_ITERATIONS).contains(&n) {
                return Err(CliError::option("--iterations", format!("{n}: expected 1 to {MAX_ITERATIONS}")));
            }
            p.iterations = n;
        }
        if let Some(a) = self.acceleration {
            p.anderson = match a {
                "anderson" => true,
                "none" => false,
                other => return Err(CliError::option("--acceleration", format!("{other}: expected anderson or none"))),
            };
        }
        Ok(p)
    }

    /// Whether any projective option was given.
    pub fn any(&self) -> bool {
        self.scheme.is_some() || self.global_solve.is_some() || self.iterations.is_some() || self.acceleration.is_some()
    }

    /// `kinds` with every projective entry given these settings; an error
    /// when they are given but no projective integrator is run.
    pub fn apply(&self, kinds: &[IntegratorKind]) -> Result<Vec<IntegratorKind>, CliError> {
        if self.any() && !kinds.iter().any(|k| k.is_projective()) {
            let option = if self.scheme.is_some() {
                "--scheme"
            } else if self.global_solve.is_some() {
                "--global-solve"
            } else if self.iterations.is_some() {
                "--iterations"
            } else {
                "--acceleration"
            };
            return Err(CliError::option(option, "applies to --integrator projective"));
        }
        let p = self.settings()?;
        Ok(kinds.iter().map(|k| if k.is_projective() { IntegratorKind::Projective(p) } else { *k }).collect())
    }
}

/// Refuses a global solve the scene cannot use (multigrid needs the cloth's grid).
pub fn check_solve<T: Real>(kind: IntegratorKind, model: &hooke::Model<T>) -> Result<(), CliError> {
    match kind {
        IntegratorKind::Projective(p) if !p.solve.supports(model) => Err(CliError::option(
            "--global-solve",
            format!("{}: needs a regular grid (the cloth); this scene is a spring list", p.solve.name()),
        )),
        _ => Ok(()),
    }
}
