//! Finding and loading ONNX Runtime (`load-dynamic`: the library is opened at
//! run time, nothing is linked or downloaded at build time).
//!
//! Search order: `$ORT_DYLIB_PATH` when set (and only it), else
//! `.ort/libonnxruntime.so.1.31.1` in the first ancestor directory of the
//! running executable that has one (a binary under `target/` finds the
//! repository's `.ort/`), else the same under the current directory and its
//! ancestors, else `<repo>/.ort/` as known when this crate was built.
//! `scripts/fetch-onnxruntime` installs the library there.

use crate::OnnxError;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The ONNX Runtime version geosem is tested with.
pub(crate) const ORT_VERSION: &str = "1.31.1";
/// The library file `scripts/fetch-onnxruntime` installs.
pub(crate) const ORT_LIB_NAME: &str = "libonnxruntime.so.1.31.1";
/// The environment variable that names the library explicitly.
pub(crate) const ORT_DYLIB_ENV: &str = "ORT_DYLIB_PATH";

/// The places [`find_library`] looks at, in order.
pub(crate) fn library_candidates() -> Vec<PathBuf> {
    if let Some(path) = std::env::var_os(ORT_DYLIB_ENV).filter(|p| !p.is_empty()) {
        return vec![PathBuf::from(path)];
    }
    let mut out: Vec<PathBuf> = Vec::new();
    let mut push = |p: PathBuf| {
        if !out.contains(&p) {
            out.push(p);
        }
    };
    let in_ancestors = |start: &Path, push: &mut dyn FnMut(PathBuf)| {
        for dir in start.ancestors() {
            push(dir.join(".ort").join(ORT_LIB_NAME));
        }
    };
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        in_ancestors(&dir, &mut push);
    }
    if let Ok(dir) = std::env::current_dir() {
        in_ancestors(&dir, &mut push);
    }
    // onnx/ is one level below the repository root.
    let built_in = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    push(built_in.join(".ort").join(ORT_LIB_NAME));
    out
}

/// The first existing candidate library, or [`OnnxError::RuntimeMissing`]
/// listing what was tried and how to get the library.
pub(crate) fn find_library() -> Result<PathBuf, OnnxError> {
    let candidates = library_candidates();
    if let Some(found) = candidates.iter().find(|p| p.is_file()) {
        return Ok(found.clone());
    }
    let explicit = std::env::var_os(ORT_DYLIB_ENV).is_some_and(|p| !p.is_empty());
    let mut tried: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
    if explicit {
        tried[0] = format!("{} (from {ORT_DYLIB_ENV})", tried[0]);
    } else {
        // The full ancestor list is long; keep the message readable.
        let n = tried.len();
        if n > 4 {
            tried.truncate(3);
            tried.push(format!("... ({} more ancestors)", n - 3));
        }
        tried.push(format!("{ORT_DYLIB_ENV} (not set)"));
    }
    Err(OnnxError::RuntimeMissing {
        tried: tried.join(", "),
    })
}

// Cached for the process and handed out to every caller: ONNX Runtime's
// error is shared, not copied.
#[derive(Clone)]
enum InitFailure {
    Missing(String),
    Load(PathBuf, std::sync::Arc<dyn std::error::Error + Send + Sync>),
}

static ENVIRONMENT: OnceLock<Result<(ort::environment::Environment, PathBuf), InitFailure>> =
    OnceLock::new();

/// The process-wide ONNX Runtime environment, loading the library on first
/// use. Later calls return the same environment (or the same error).
pub(crate) fn environment() -> Result<ort::environment::Environment, OnnxError> {
    ENVIRONMENT
        .get_or_init(init)
        .as_ref()
        .map(|(env, _)| env.clone())
        .map_err(|failure| match failure.clone() {
            InitFailure::Missing(tried) => OnnxError::RuntimeMissing { tried },
            InitFailure::Load(path, source) => OnnxError::RuntimeLoad { path, source },
        })
}

/// A session on the model file `path`: `threads` for one operator, one
/// operator at a time (the detector's and the segmenter's way).
pub(crate) fn open_session(
    path: &Path,
    threads: usize,
) -> Result<ort::session::Session, OnnxError> {
    let env = environment()?;
    let load_err = |source: ort::Error| OnnxError::ModelLoad {
        path: path.to_path_buf(),
        source,
    };
    let mut builder = ort::session::Session::builder(&env)
        .map_err(load_err)?
        .with_intra_threads(threads)
        .map_err(|e| load_err(e.into()))?
        .with_inter_threads(1)
        .map_err(|e| load_err(e.into()))?;
    builder.commit_from_file(path).map_err(load_err)
}

fn init() -> Result<(ort::environment::Environment, PathBuf), InitFailure> {
    let path = find_library().map_err(|e| match e {
        OnnxError::RuntimeMissing { tried } => InitFailure::Missing(tried),
        other => InitFailure::Missing(other.to_string()),
    })?;
    let builder = ort::init_from(&path)
        .map_err(|e| InitFailure::Load(path.clone(), std::sync::Arc::new(e)))?;
    let env = builder
        .with_name("geosem")
        .build()
        .map_err(|e| InitFailure::Load(path.clone(), std::sync::Arc::new(e)))?;
    Ok((env, path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_runtime_message_says_how_to_get_it() {
        let e = OnnxError::RuntimeMissing {
            tried: "/x/.ort/libonnxruntime.so.1.31.1".into(),
        };
        let text = e.to_string();
        assert!(text.contains("scripts/fetch-onnxruntime"), "{text}");
        assert!(
            text.contains("pip download --no-deps --only-binary=:all: --platform manylinux_2_28_x86_64 --python-version 3.11 onnxruntime==1.31.1"),
            "{text}"
        );
        assert!(text.contains("ORT_DYLIB_PATH"), "{text}");
        assert!(text.contains("/x/.ort/"), "{text}");
    }

    #[test]
    fn candidates_include_the_repository_ort_folder() {
        if std::env::var_os(ORT_DYLIB_ENV).is_some() {
            return;
        }
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let want = repo.join(".ort").join(ORT_LIB_NAME);
        assert!(library_candidates().contains(&want));
    }
}
