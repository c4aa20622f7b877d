//! Every way a `hooke` command can fail; each exits with status 2.

use hooke::{BackendError, SceneError, SimError};

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{option}: {message}")]
    Option { option: &'static str, message: String },
    #[error("{0}")]
    Scene(#[from] SceneError),
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{0}")]
    Backend(#[from] BackendError),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("the {integrator} integrator does not run on the {backend} backend: {reason}")]
    Unsupported { integrator: String, backend: String, reason: String },
    #[error("{backend}: {reason}")]
    BackendUnavailable { backend: String, reason: String },
}

impl CliError {
    pub fn option(option: &'static str, message: impl Into<String>) -> Self {
        CliError::Option { option, message: message.into() }
    }
}
