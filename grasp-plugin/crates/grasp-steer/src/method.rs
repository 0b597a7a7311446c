//! The generation methods compared in the paper (Sec. V-A) and the proposed one.

use serde::{Deserialize, Serialize};

/// How grasps are produced from the prior.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// `N` prior samples, evaluated but not filtered.
    Plain,
    /// `N` prior samples, keeping only those with every hard verdict satisfied (so usually fewer
    /// than `N`).
    Rejection,
    /// `M` prior samples, keeping the `N` with the highest reward.
    Oversample,
    /// Gradient-free guidance of each denoising step (a guided prior, no resampling).
    Guidance,
    /// Feynman–Kac steering: difference potential on Tweedie estimates, resampling and
    /// tangent-space rejuvenation of duplicates (paper Sec. IV-A).
    Fk,
    /// FK steering plus local refinement near the end of the trajectory (paper Sec. IV-B).
    FkLr,
}

impl Method {
    /// Every method, in the order of the paper's tables.
    pub const ALL: [Method; 6] = [
        Method::Plain,
        Method::Rejection,
        Method::Oversample,
        Method::Guidance,
        Method::Fk,
        Method::FkLr,
    ];

    /// The CLI / JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Plain => "plain",
            Method::Rejection => "rejection",
            Method::Oversample => "oversample",
            Method::Guidance => "guidance",
            Method::Fk => "fk",
            Method::FkLr => "fk-lr",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(feature = "clap")]
    #[test]
    fn cli_names_agree() {
        use clap::ValueEnum;
        for m in Method::ALL {
            assert_eq!(m.to_possible_value().unwrap().get_name(), m.name());
        }
    }

    #[test]
    fn json_and_display_names_agree() {
        for m in Method::ALL {
            assert_eq!(
                serde_json::to_string(&m).unwrap(),
                format!("\"{}\"", m.name())
            );
            assert_eq!(m.to_string(), m.name());
        }
    }
}
