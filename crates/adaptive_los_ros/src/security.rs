//! SROS2 from rcl's variables: whether a node joins the DDS domain with
//! DDS Security (authentication, access control, encryption), and with
//! which enclave's files. The decision is pure ([`decide`]); the `security`
//! cargo feature builds RustDDS's security plugins that use it
//! ([`super::context`]).
//!
//! rcl's rules (`rcl/security.c`, `rmw_dds_common/security.cpp`):
//!
//! * `ROS_SECURITY_ENABLE=true` (exactly) turns security on; anything else
//!   leaves it off.
//! * `ROS_SECURITY_STRATEGY=Enforce` makes every problem fatal; anything
//!   else is `Permissive`: a node whose enclave is missing or incomplete
//!   runs without security, with a warning.
//! * The enclave is `ROS_SECURITY_ENCLAVE_OVERRIDE`, else `--ros-args
//!   --enclave NAME`, else `/`; its files are in
//!   `$ROS_SECURITY_KEYSTORE/enclaves/<enclave>` (the SROS2 keystore
//!   layout; `launch_scripts/sros2_keystore.py` makes one).
//!
//! Beyond rcl: a build without the `security` feature, or the Zenoh
//! backend (ros2-client has no Zenoh security), counts as a problem of the
//! same kind: fatal on `Enforce`, a warning on `Permissive`.

use std::path::{Path, PathBuf};

use super::middleware::Rmw;

/// The files DDS Security needs in an enclave (rmw_dds_common's names).
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// `ROS_SECURITY_STRATEGY`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Run unsecured, with a warning, when the enclave cannot be used.
    Permissive,
    /// Refuse to start unless the enclave can be used.
    Enforce,
}

/// rcl's security variables, as read.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SecurityVars {
    /// `ROS_SECURITY_ENABLE`.
    pub enable: Option<String>,
    /// `ROS_SECURITY_STRATEGY`.
    pub strategy: Option<String>,
    /// `ROS_SECURITY_KEYSTORE`.
    pub keystore: Option<String>,
    /// `ROS_SECURITY_ENCLAVE_OVERRIDE`.
    pub enclave_override: Option<String>,
}

impl SecurityVars {
    /// From the environment (empty values count as unset, as in rcl).
    pub fn from_env() -> SecurityVars {
        // Lossy, not `var().ok()`: a keystore path that is not UTF-8 must
        // not count as unset (it then names no directory and says so).
        let var = |k: &str| {
            std::env::var_os(k)
                .map(|v| v.to_string_lossy().into_owned())
                .filter(|v| !v.is_empty())
        };
        SecurityVars {
            enable: var("ROS_SECURITY_ENABLE"),
            strategy: var("ROS_SECURITY_STRATEGY"),
            keystore: var("ROS_SECURITY_KEYSTORE"),
            enclave_override: var("ROS_SECURITY_ENCLAVE_OVERRIDE"),
        }
    }

    /// `ROS_SECURITY_ENABLE=true`, exactly (rcl compares the string).
    pub fn enabled(&self) -> bool {
        self.enable.as_deref() == Some("true")
    }

    /// `Enforce` exactly, else permissive (rcl).
    pub fn strategy(&self) -> Strategy {
        match self.strategy.as_deref() {
            Some("Enforce") => Strategy::Enforce,
            _ => Strategy::Permissive,
        }
    }
}

/// Why security cannot be used as asked (fatal on `Enforce`; the text of
/// the warning on `Permissive`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SecurityError {
    /// The enclave name is not an absolute ROS name.
    #[error("invalid enclave {0:?}: must be absolute, like /vessel/los_guidance (letters, digits, _ and /)")]
    BadEnclave(String),
    /// `ROS_SECURITY_KEYSTORE` is unset.
    #[error("ROS_SECURITY_ENABLE=true but ROS_SECURITY_KEYSTORE is not set")]
    NoKeystore,
    /// The enclave's directory or some of its files are missing.
    #[error("enclave {enclave:?}: {dir} lacks {missing:?} (make a keystore with launch_scripts/sros2_keystore.py)")]
    MissingFiles {
        /// The enclave name.
        enclave: String,
        /// Its directory in the keystore.
        dir: String,
        /// The files not there.
        missing: Vec<&'static str>,
    },
    /// Built without the `security` feature.
    #[error("ROS_SECURITY_ENABLE=true, but this build has no DDS Security: rebuild with `cargo build --release --features security`")]
    NotBuilt,
    /// The Zenoh backend has no security in ros2-client 0.12.1.
    #[error("ROS_SECURITY_ENABLE=true, but ros2-client's Zenoh backend has no security (rmw_zenoh's TLS and access control are not supported): use DDS")]
    Zenoh,
}

/// What a node does about security.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Decision {
    /// No security: not asked for.
    Off,
    /// No security although asked for (`Permissive`): say why.
    Unsecured(SecurityError),
    /// DDS Security with the files in this directory.
    Secure {
        /// The enclave name.
        enclave: String,
        /// `$ROS_SECURITY_KEYSTORE/enclaves/<enclave>`.
        dir: PathBuf,
    },
}

/// Is `name` an absolute ROS name, as an enclave must be (`/` included)?
fn valid_enclave(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('/') else {
        return false;
    };
    rest.is_empty()
        || rest.split('/').all(|part| {
            !part.is_empty()
                && !part.starts_with(|c: char| c.is_ascii_digit())
                && part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
}

/// The enclave's directory in a keystore.
pub fn enclave_dir(keystore: &Path, enclave: &str) -> PathBuf {
    enclave
        .split('/')
        .filter(|p| !p.is_empty())
        .fold(keystore.join("enclaves"), |dir, part| dir.join(part))
}

/// Decide from the variables, the `--enclave` argument, the middleware,
/// whether this build has security, and which files exist.
///
/// # Errors
/// On `Enforce`, any reason the enclave cannot be used, a malformed name
/// included; on `Permissive` none (the reason becomes the warning of
/// [`Decision::Unsecured`]).
pub fn decide(
    vars: &SecurityVars,
    enclave_arg: Option<&str>,
    rmw: Rmw,
    built: bool,
    exists: impl Fn(&Path) -> bool,
) -> Result<Decision, SecurityError> {
    if !vars.enabled() {
        return Ok(Decision::Off);
    }
    let enclave = vars
        .enclave_override
        .as_deref()
        .or(enclave_arg)
        .unwrap_or("/")
        .to_string();
    let usable = || -> Result<PathBuf, SecurityError> {
        if !valid_enclave(&enclave) {
            return Err(SecurityError::BadEnclave(enclave.clone()));
        }
        if rmw == Rmw::Zenoh {
            return Err(SecurityError::Zenoh);
        }
        if !built {
            return Err(SecurityError::NotBuilt);
        }
        let keystore = vars.keystore.as_deref().ok_or(SecurityError::NoKeystore)?;
        let dir = enclave_dir(Path::new(keystore), &enclave);
        let missing: Vec<&'static str> = ENCLAVE_FILES
            .into_iter()
            .filter(|f| !exists(&dir.join(f)))
            .collect();
        if missing.is_empty() {
            Ok(dir)
        } else {
            Err(SecurityError::MissingFiles {
                enclave: enclave.clone(),
                dir: dir.display().to_string(),
                missing,
            })
        }
    };
    match (usable(), vars.strategy()) {
        (Ok(dir), _) => Ok(Decision::Secure { enclave, dir }),
        (Err(e), Strategy::Enforce) => Err(e),
        (Err(e), Strategy::Permissive) => Ok(Decision::Unsecured(e)),
    }
}

/// [`decide`] from the environment, for this build, on the file system.
///
/// # Errors
/// As [`decide`].
pub fn decide_from_env(enclave_arg: Option<&str>, rmw: Rmw) -> Result<Decision, SecurityError> {
    decide(
        &SecurityVars::from_env(),
        enclave_arg,
        rmw,
        cfg!(feature = "security"),
        Path::is_file,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(enable: &str, strategy: &str, keystore: &str, over: &str) -> SecurityVars {
        let o = |s: &str| (!s.is_empty()).then(|| s.to_string());
        SecurityVars {
            enable: o(enable),
            strategy: o(strategy),
            keystore: o(keystore),
            enclave_override: o(over),
        }
    }

    fn all(_: &Path) -> bool {
        true
    }

    #[test]
    fn off_unless_exactly_true() {
        for enable in ["", "false", "TRUE", "1", "True"] {
            let d = decide(
                &vars(enable, "Enforce", "/ks", ""),
                None,
                Rmw::Dds,
                true,
                all,
            );
            assert_eq!(d, Ok(Decision::Off), "{enable:?}");
        }
    }

    #[test]
    fn enclave_from_override_then_argument_then_root() {
        let d = |over: &str, arg: Option<&str>| {
            decide(
                &vars("true", "Enforce", "/ks", over),
                arg,
                Rmw::Dds,
                true,
                all,
            )
        };
        let secure = |enclave: &str, dir: &str| {
            Ok(Decision::Secure {
                enclave: enclave.into(),
                dir: dir.into(),
            })
        };
        assert_eq!(
            d("", Some("/vessel/los_guidance")),
            secure("/vessel/los_guidance", "/ks/enclaves/vessel/los_guidance")
        );
        assert_eq!(
            d("/other", Some("/vessel/los_guidance")),
            secure("/other", "/ks/enclaves/other")
        );
        assert_eq!(d("", None), secure("/", "/ks/enclaves"));
        for bad in ["vessel", "/vessel/", "//x", "/a b", "/1x", "/a/-"] {
            assert_eq!(
                d("", Some(bad)),
                Err(SecurityError::BadEnclave(bad.into())),
                "{bad}"
            );
            // Permissive: rcl builds a directory from any override and
            // runs unsecured when it is not there.
            assert_eq!(
                decide(
                    &vars("true", "Permissive", "/ks", bad),
                    None,
                    Rmw::Dds,
                    true,
                    |_| true
                ),
                Ok(Decision::Unsecured(SecurityError::BadEnclave(bad.into()))),
                "{bad}"
            );
        }
    }

    #[test]
    fn missing_files_fatal_on_enforce_a_warning_on_permissive() {
        let only_certs = |p: &Path| p.extension().is_some_and(|e| e == "pem");
        let e = decide(
            &vars("true", "Enforce", "/ks", ""),
            Some("/n"),
            Rmw::Dds,
            true,
            only_certs,
        )
        .unwrap_err();
        assert_eq!(
            e,
            SecurityError::MissingFiles {
                enclave: "/n".into(),
                dir: "/ks/enclaves/n".into(),
                missing: vec!["governance.p7s", "permissions.p7s"],
            }
        );
        for strategy in ["", "Permissive", "enforce"] {
            let d = decide(
                &vars("true", strategy, "/ks", ""),
                Some("/n"),
                Rmw::Dds,
                true,
                only_certs,
            );
            assert!(
                matches!(
                    d,
                    Ok(Decision::Unsecured(SecurityError::MissingFiles { .. }))
                ),
                "{strategy:?}: {d:?}"
            );
        }
    }

    #[test]
    fn no_keystore_no_feature_or_zenoh() {
        let enforce = |ks: &str, rmw: Rmw, built: bool| {
            decide(&vars("true", "Enforce", ks, ""), None, rmw, built, all)
        };
        assert_eq!(enforce("", Rmw::Dds, true), Err(SecurityError::NoKeystore));
        assert_eq!(
            enforce("/ks", Rmw::Dds, false),
            Err(SecurityError::NotBuilt)
        );
        assert_eq!(enforce("/ks", Rmw::Zenoh, true), Err(SecurityError::Zenoh));
        let permissive = decide(&vars("true", "", "/ks", ""), None, Rmw::Dds, false, all);
        assert_eq!(permissive, Ok(Decision::Unsecured(SecurityError::NotBuilt)));
    }
}
