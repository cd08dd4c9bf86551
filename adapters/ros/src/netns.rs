//! Keep DDS tests off real networks: a test that starts DDS participants
//! calls [`isolate`] first. Inside a network namespace whose only interface
//! is `lo` it returns and the test runs; anywhere else it re-runs the same
//! test in a fresh namespace (`unshare --net`, then `lo` up with multicast)
//! and reports the child's result, or fails with a clear message when no
//! namespace can be made. It never lets a participant start on a real
//! interface.
//!
//! `/sys/class/net` shows the interfaces of the namespace sysfs was mounted
//! in, not the caller's: the check reads `/proc/self/net/dev`.

use std::process::Command;

/// Set in the re-run child, so a failed isolation cannot loop.
pub const CHILD_ENV: &str = "GEOSEM_NETNS_CHILD";

/// The interfaces of this process's network namespace.
pub fn interfaces() -> std::io::Result<Vec<String>> {
    let text = std::fs::read_to_string("/proc/self/net/dev")?;
    Ok(text
        .lines()
        .skip(2)
        .filter_map(|l| l.split(':').next())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect())
}

/// True when the only interface is `lo`.
pub fn loopback_only() -> bool {
    matches!(interfaces(), Ok(ifs) if ifs == ["lo"])
}

/// The outcome of [`isolate`].
#[derive(Debug, PartialEq, Eq)]
pub enum Isolation {
    /// We are inside a loopback-only namespace: run the test body.
    Inside,
    /// The test ran (and passed) in a child; the caller returns at once.
    RanInChild,
}

/// Make sure the test `test_name` (its full path in the test binary, as
/// `--exact` wants it) runs inside a loopback-only network namespace.
///
/// Panics (failing the test) when the child fails or no namespace can be
/// made.
pub fn isolate(test_name: &str) -> Isolation {
    if loopback_only() {
        return Isolation::Inside;
    }
    rerun_in_fresh_namespace(test_name, "")
}

/// Like [`isolate`], but always in a fresh namespace of the test's own
/// (never one the caller was already in), after `setup`: shell commands run
/// as root inside it once `lo` is up, such as giving `lo` more addresses
/// (`ip addr add 10.0.0.1/32 dev lo`) so that a test can listen where a
/// refused address would connect, with nothing leaving the namespace.
pub fn isolate_with(test_name: &str, setup: &str) -> Isolation {
    if std::env::var_os(CHILD_ENV).is_some() && loopback_only() {
        return Isolation::Inside;
    }
    rerun_in_fresh_namespace(test_name, setup)
}

fn rerun_in_fresh_namespace(test_name: &str, setup: &str) -> Isolation {
    if std::env::var_os(CHILD_ENV).is_some() {
        panic!(
            "refusing to run {test_name}: still not in a loopback-only network namespace after unshare \
             (interfaces: {:?})",
            interfaces()
        );
    }
    let exe =
        std::env::current_exe().unwrap_or_else(|e| panic!("cannot find the test binary: {e}"));
    let setup = if setup.is_empty() {
        String::new()
    } else {
        format!(" && {setup}")
    };
    let status = Command::new("unshare")
        .arg("--net")
        .arg("--")
        .arg("sh")
        .arg("-c")
        .arg(format!(
            "ip link set lo up && ip link set lo multicast on{setup} && exec \"$0\" \"$@\""
        ))
        .arg(&exe)
        .args([test_name, "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD_ENV, "1")
        .status();
    match status {
        Ok(s) if s.success() => Isolation::RanInChild,
        Ok(s) => panic!("{test_name} failed inside its network namespace ({s})"),
        Err(e) => panic!(
            "{test_name} needs a private network namespace with only loopback (DDS must not touch real \
             interfaces), but `unshare --net` could not run: {e}. Run the tests as root (or with \
             CAP_SYS_ADMIN) on a system with util-linux `unshare` and iproute2 `ip`."
        ),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn lists_interfaces() {
        let ifs = super::interfaces().unwrap();
        assert!(ifs.iter().any(|i| i == "lo"), "{ifs:?}");
    }
}
