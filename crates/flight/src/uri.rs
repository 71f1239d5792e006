//! Crazyflie link URIs, validated before anything is opened.

use std::net::{SocketAddr, ToSocketAddrs};

/// A parsed URI.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkUri {
    /// `udp://HOST:PORT`: one CRTP packet per datagram (CrazySim, `trinav sitl`).
    Udp(SocketAddr),
    /// `radio://N/CHANNEL/RATE[/ADDRESS]`: a Crazyradio.
    Radio(String),
    /// `usb://N`: the vehicle's own USB port.
    Usb(String),
}

/// Why a URI is not usable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--uri `{uri}`: {reason}")]
pub struct UriError {
    /// The URI given.
    pub uri: String,
    /// What is wrong and what is expected.
    pub reason: String,
}

impl std::str::FromStr for LinkUri {
    type Err = UriError;

    fn from_str(s: &str) -> Result<Self, UriError> {
        let err = |reason: String| UriError { uri: s.to_string(), reason };
        if let Some(rest) = s.strip_prefix("udp://") {
            let (host, port) = rest
                .rsplit_once(':')
                .ok_or_else(|| err("expected udp://HOST:PORT, e.g. udp://127.0.0.1:19850".into()))?;
            let port: u16 = port
                .parse()
                .ok()
                .filter(|p| *p > 0)
                .ok_or_else(|| err(format!("port `{port}` must be an integer in [1, 65535]")))?;
            let addr = (host, port)
                .to_socket_addrs()
                .map_err(|e| err(format!("host `{host}` does not resolve: {e}")))?
                .next()
                .ok_or_else(|| err(format!("host `{host}` has no address")))?;
            return Ok(LinkUri::Udp(addr));
        }
        if let Some(rest) = s.strip_prefix("radio://") {
            let parts: Vec<&str> = rest.split('/').collect();
            let usage = "expected radio://N/CHANNEL/RATE[/ADDRESS], e.g. radio://0/80/2M/E7E7E7E7E7";
            if !(3..=4).contains(&parts.len()) {
                return Err(err(usage.into()));
            }
            if parts[0].parse::<u8>().is_err() {
                return Err(err(format!(
                    "radio index `{}` must be an integer (0 for the first Crazyradio)",
                    parts[0]
                )));
            }
            if !parts[1].parse::<u8>().is_ok_and(|c| c <= 125) {
                return Err(err(format!("channel `{}` must be an integer in [0, 125]", parts[1])));
            }
            if !["250K", "1M", "2M"].contains(&parts[2]) {
                return Err(err(format!("data rate `{}` must be 250K, 1M or 2M", parts[2])));
            }
            if let Some(a) = parts.get(3) {
                if a.len() != 10 || !a.chars().all(|c| c.is_ascii_hexdigit()) {
                    return Err(err(format!("address `{a}` must be 10 hexadecimal digits, e.g. E7E7E7E7E7")));
                }
            }
            return Ok(LinkUri::Radio(s.to_string()));
        }
        if let Some(rest) = s.strip_prefix("usb://") {
            if rest.parse::<u8>().is_err() {
                return Err(err("expected usb://N, e.g. usb://0".into()));
            }
            return Ok(LinkUri::Usb(s.to_string()));
        }
        Err(err("unknown scheme; expected radio://, usb:// or udp://".into()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn good_uris_parse() {
        assert_eq!(
            "udp://127.0.0.1:19850".parse::<LinkUri>().unwrap(),
            LinkUri::Udp("127.0.0.1:19850".parse().unwrap())
        );
        assert!(matches!("radio://0/80/2M/E7E7E7E7E7".parse::<LinkUri>().unwrap(), LinkUri::Radio(_)));
        assert!(matches!("radio://0/80/250K".parse::<LinkUri>().unwrap(), LinkUri::Radio(_)));
        assert!(matches!("usb://0".parse::<LinkUri>().unwrap(), LinkUri::Usb(_)));
    }

    #[test]
    fn malformed_uris_name_the_part_that_is_wrong() {
        let e = |s: &str| s.parse::<LinkUri>().unwrap_err().to_string();
        assert!(e("udp://127.0.0.1").contains("udp://HOST:PORT"));
        assert!(e("udp://127.0.0.1:0").contains("port"));
        assert!(e("radio://0/200/2M").contains("channel"));
        assert!(e("radio://0/80/3M").contains("data rate"));
        assert!(e("radio://0/80/2M/XYZ").contains("address"));
        assert!(e("tcp://x").contains("unknown scheme"));
    }
}
