//! The error type shared by mesh generation, validation and file I/O.

/// Everything that can go wrong while building, checking, reading or writing a mesh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// A file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned, as given by the caller.
        path: String,
        /// The underlying operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A TetGen file is malformed or inconsistent at a given line.
    #[error("{file}:{line}: {message}")]
    Parse {
        /// The file name used in the message.
        file: String,
        /// The 1-based line number the problem was found on.
        line: usize,
        /// What is wrong there.
        message: String,
    },
    /// A mesh or a request is invalid, e.g. "tet 12 is degenerate: flat, …".
    #[error("{0}")]
    Invalid(String),
}
