//! The error of both link layers, and its mapping onto the backend's error.

use super::transport::TransportError;
use crate::backend::BackendError;
use thiserror::Error;

/// A link-layer failure.
#[derive(Debug, Error)]
pub enum LinkError {
    /// The transport failed or closed.
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// No (complete) reply in time.
    #[error("no reply to `{command}` within {timeout_ms} ms")]
    Timeout {
        /// The command.
        command: String,
        /// The timeout.
        timeout_ms: u64,
    },
    /// A reply that does not parse or does not belong to the command.
    #[error("bad reply to `{command}`: {detail}")]
    Protocol {
        /// The command.
        command: String,
        /// What was wrong.
        detail: String,
    },
    /// The controller answered with an error code.
    #[error("error {code} ({name}) in reply to `{command}`", name = super::sdh::ascii::error_name(*code))]
    Device {
        /// The command.
        command: String,
        /// Return code.
        code: u16,
    },
    /// A value the link refuses to send.
    #[error("refusing to send `{command}`: {detail}")]
    InvalidArgument {
        /// The command.
        command: String,
        /// Why.
        detail: String,
    },
}

impl LinkError {
    /// Whether a retry can help (timeouts, garbage, device error replies; not a closed link).
    pub fn is_retryable(&self) -> bool {
        matches!(
            self,
            LinkError::Timeout { .. } | LinkError::Protocol { .. } | LinkError::Device { .. }
        )
    }

    /// As a backend error of `device` ("joint controller" or "tactile controller").
    pub fn into_backend(self, device: &'static str) -> BackendError {
        match self {
            LinkError::Device { command, code } => BackendError::Device {
                device,
                command,
                code,
                name: super::sdh::ascii::error_name(code),
            },
            other => BackendError::Communication {
                device,
                detail: other.to_string(),
            },
        }
    }
}
