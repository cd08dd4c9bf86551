//! Which hosts a SPARQL endpoint may be on: loopback only, unless the user
//! opts out by name (`--allow-remote-knowledge`, [`Reach::Remote`]).
//!
//! The check is made on the URL as text, before any socket or name lookup:
//! [`check_url`] parses the host with the same URI parser ureq uses
//! (`http::Uri`, so `http://127.0.0.1@10.0.0.1/` is host `10.0.0.1`) and
//! accepts only a literal loopback address (`127.0.0.0/8`, `[::1]`) or
//! `localhost`. `localhost` is never looked up: [`LoopbackResolver`] maps it
//! to 127.0.0.1 itself, because `/etc/hosts` or a resolver could point the
//! name anywhere. Spellings that libc would also read as loopback
//! (`127.1`, `2130706433`, `::ffff:127.0.0.1`) are refused as not literal.
//!
//! The loopback agent resolves every address through [`LoopbackResolver`],
//! which refuses any other host, takes no proxy from the environment and
//! follows no redirect: nothing the server answers can take the client off
//! loopback.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use ureq::http::Uri;

/// Which hosts an endpoint may be on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Reach {
    /// 127.0.0.0/8, `[::1]` and `localhost` (as 127.0.0.1), nothing else.
    #[default]
    Loopback,
    /// Any host, looked up by the system resolver (`--allow-remote-knowledge`).
    Remote,
}

/// A URL refused before anything was sent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ReachError {
    /// Not a URL with a host (`http://HOST[:PORT]/...`).
    #[error("SPARQL endpoint {url}: not an http:// URL with a host: {message}")]
    BadUrl { url: String, message: String },
    /// The host is not loopback and remote endpoints were not allowed.
    #[error(
        "SPARQL endpoint {url}: host {host} is not a loopback address (127.0.0.0/8, [::1] or localhost); \
         nothing was sent. Pass --allow-remote-knowledge to use an endpoint on another host"
    )]
    NotLoopback { url: String, host: String },
}

/// The address a loopback-only client may connect to for `uri`, or `None`
/// when the host is not loopback (no lookup is made either way).
fn loopback_addr(uri: &Uri) -> Option<SocketAddr> {
    let host = uri.host()?;
    let port = uri.port_u16().unwrap_or(80);
    let ip = if host.eq_ignore_ascii_case("localhost") {
        IpAddr::V4(Ipv4Addr::LOCALHOST)
    } else {
        let literal = host
            .strip_prefix('[')
            .and_then(|h| h.strip_suffix(']'))
            .unwrap_or(host);
        literal.parse::<IpAddr>().ok().filter(IpAddr::is_loopback)?
    };
    Some(SocketAddr::new(ip, port))
}

/// Check `url` against `reach` without sending or looking up anything.
pub(crate) fn check_url(url: &str, reach: Reach) -> Result<(), ReachError> {
    let bad = |message: &str| ReachError::BadUrl {
        url: url.into(),
        message: message.into(),
    };
    let uri: Uri = url
        .parse()
        .map_err(|e: ureq::http::uri::InvalidUri| bad(&e.to_string()))?;
    if uri.scheme_str() != Some("http") {
        return Err(bad("only http:// endpoints are supported"));
    }
    let Some(host) = uri.host().filter(|h| !h.is_empty()) else {
        return Err(bad("no host"));
    };
    if reach == Reach::Loopback && loopback_addr(&uri).is_none() {
        return Err(ReachError::NotLoopback {
            url: url.into(),
            host: host.into(),
        });
    }
    Ok(())
}

/// The resolver of a loopback-only agent: literal loopback addresses and
/// `localhost` (127.0.0.1), without any lookup; every other host is an error
/// before a socket exists. [`check_url`] already refused the URL the user
/// gave; this also holds for anything else the agent might be asked to reach.
#[derive(Debug, Default)]
pub(crate) struct LoopbackResolver;

impl ureq::unversioned::resolver::Resolver for LoopbackResolver {
    fn resolve(
        &self,
        uri: &Uri,
        _config: &ureq::config::Config,
        _timeout: ureq::unversioned::transport::NextTimeout,
    ) -> Result<ureq::unversioned::resolver::ResolvedSocketAddrs, ureq::Error> {
        let Some(addr) = loopback_addr(uri) else {
            return Err(ureq::Error::Other(Box::new(ReachError::NotLoopback {
                url: uri.to_string(),
                host: uri.host().unwrap_or("").into(),
            })));
        };
        let mut addrs = self.empty();
        addrs.push(addr);
        Ok(addrs)
    }
}

/// The HTTP agent for `reach`: never follows redirects (a SPARQL endpoint
/// has no reason to send one, and a POST must not silently become a GET
/// elsewhere); a loopback agent also ignores `HTTP_PROXY` and resolves
/// through [`LoopbackResolver`].
pub(crate) fn agent(
    reach: Reach,
    config: ureq::config::ConfigBuilder<ureq::typestate::AgentScope>,
) -> ureq::Agent {
    let config = config.max_redirects(0);
    match reach {
        Reach::Remote => config.build().into(),
        Reach::Loopback => ureq::Agent::with_parts(
            config.proxy(None).build(),
            ureq::unversioned::transport::DefaultConnector::default(),
            LoopbackResolver,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ureq::unversioned::resolver::Resolver;

    fn loopback(url: &str) -> Result<(), ReachError> {
        check_url(url, Reach::Loopback)
    }

    #[test]
    fn literal_loopback_addresses_and_localhost_are_accepted() {
        for url in [
            "http://127.0.0.1:7878/",
            "http://127.3.4.5/sparql",
            "http://[::1]:8080/",
            "http://localhost:3030/ds/",
            "http://LocalHost/",
        ] {
            assert_eq!(loopback(url), Ok(()), "{url}");
        }
    }

    #[test]
    fn private_addresses_and_host_names_are_refused_naming_the_opt_out() {
        for (url, host) in [
            ("http://10.0.0.1:1/", "10.0.0.1"),
            ("http://192.168.1.1:9/", "192.168.1.1"),
            ("http://example.invalid/", "example.invalid"),
            ("http://127.0.0.1@10.0.0.1/", "10.0.0.1"),
            ("http://127.1/", "127.1"),
            ("http://2130706433/", "2130706433"),
            ("http://[::ffff:127.0.0.1]/", "[::ffff:127.0.0.1]"),
            ("http://[fe80::1]/", "[fe80::1]"),
            ("http://localhost./", "localhost."),
            ("http://0.0.0.0:80/", "0.0.0.0"),
        ] {
            let e = loopback(url).unwrap_err();
            assert_eq!(
                e,
                ReachError::NotLoopback {
                    url: url.into(),
                    host: host.into()
                },
                "{url}"
            );
            let text = e.to_string();
            assert!(
                text.contains(url) && text.contains("--allow-remote-knowledge"),
                "{text}"
            );
        }
    }

    #[test]
    fn remote_reach_accepts_other_hosts_but_still_only_http() {
        assert_eq!(check_url("http://10.0.0.1:1/", Reach::Remote), Ok(()));
        assert_eq!(check_url("http://example.invalid/", Reach::Remote), Ok(()));
        for url in [
            "https://127.0.0.1/",
            "ftp://127.0.0.1/",
            "127.0.0.1:80",
            "http:///x",
            "",
        ] {
            assert!(
                matches!(
                    check_url(url, Reach::Remote),
                    Err(ReachError::BadUrl { .. })
                ),
                "{url}"
            );
        }
    }

    fn resolve(url: &str) -> Result<Vec<SocketAddr>, ureq::Error> {
        let config = ureq::config::Config::default();
        let timeout = ureq::unversioned::transport::NextTimeout {
            after: ureq::unversioned::transport::time::Duration::NotHappening,
            reason: ureq::Timeout::Resolve,
            per_read: None,
            per_write: None,
        };
        LoopbackResolver
            .resolve(&url.parse().unwrap(), &config, timeout)
            .map(|a| a.iter().copied().collect())
    }

    #[test]
    fn the_loopback_resolver_maps_localhost_without_a_lookup_and_refuses_other_hosts() {
        assert_eq!(
            resolve("http://localhost:3030/").unwrap(),
            ["127.0.0.1:3030".parse().unwrap()]
        );
        assert_eq!(
            resolve("http://[::1]/").unwrap(),
            ["[::1]:80".parse().unwrap()]
        );
        // A refusal from our check, not a failed lookup (HostNotFound).
        for url in ["http://10.0.0.1:1/", "http://example.invalid/"] {
            match resolve(url) {
                Err(ureq::Error::Other(e)) => assert!(
                    e.to_string().contains("not a loopback address"),
                    "{url}: {e}"
                ),
                other => panic!("{url}: {other:?}"),
            }
        }
    }
}
