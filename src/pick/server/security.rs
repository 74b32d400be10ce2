//! Request guard of the picker. The server listens on loopback only, but any page open in the
//! same browser can still send requests to 127.0.0.1, so every request must
//! 1. carry the per-run token (`?token=` or the `X-Packmap-Token` header);
//! 2. name a loopback `Host` with this port (defeats DNS rebinding, where a foreign name resolves to
//!    127.0.0.1 and the page becomes "same-origin" with us);
//! 3. come with no foreign `Origin` and no cross-site `Sec-Fetch-Site`.
//!
//! No CORS headers are ever sent, so browsers also keep foreign pages from reading any response.

use std::net::SocketAddr;

use axum::extract::{Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::token;

/// What a request must match.
#[derive(Debug, Clone)]
pub(crate) struct Guard {
    pub(crate) token: String,
    pub(crate) port: u16,
}

impl Guard {
    fn allowed_hosts(&self) -> [String; 3] {
        [
            format!("127.0.0.1:{}", self.port),
            format!("localhost:{}", self.port),
            format!("[::1]:{}", self.port),
        ]
    }

    /// `Ok` or the reason for a 403.
    pub(crate) fn check(
        &self,
        headers: &HeaderMap,
        query: Option<&str>,
    ) -> Result<(), &'static str> {
        let host = headers
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .ok_or("missing Host header")?;
        if !self
            .allowed_hosts()
            .iter()
            .any(|a| a.eq_ignore_ascii_case(host))
        {
            return Err("Host is not this loopback server");
        }
        if let Some(origin) = headers.get(header::ORIGIN) {
            let origin = origin.to_str().map_err(|_| "unreadable Origin")?;
            let ok = self
                .allowed_hosts()
                .iter()
                .any(|a| origin.eq_ignore_ascii_case(&format!("http://{a}")));
            if !ok {
                return Err("foreign Origin");
            }
        }
        if headers
            .get("sec-fetch-site")
            .and_then(|v| v.to_str().ok())
            .is_some_and(|v| v.eq_ignore_ascii_case("cross-site"))
        {
            return Err("cross-site request");
        }
        let from_header = headers.get("x-packmap-token").and_then(|v| v.to_str().ok());
        let from_query = query.and_then(|q| {
            q.split('&')
                .filter_map(|kv| kv.split_once('='))
                .find(|(k, _)| *k == "token")
                .map(|(_, v)| v)
        });
        match from_header.or(from_query) {
            Some(t) if token::matches(&self.token, t) => Ok(()),
            Some(_) => Err("wrong token"),
            None => Err("missing token: open the URL that `packmap pick` printed"),
        }
    }
}

/// The middleware: refuse with 403 and a reason, else add the hardening headers to the response.
pub(crate) async fn guard(
    State(g): State<std::sync::Arc<Guard>>,
    req: Request,
    next: Next,
) -> Response {
    if let Err(reason) = g.check(req.headers(), req.uri().query()) {
        return (StatusCode::FORBIDDEN, format!("forbidden: {reason}\n")).into_response();
    }
    let mut resp = next.run(req).await;
    let h = resp.headers_mut();
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(
            "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; script-src 'self'; \
             connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'",
        ),
    );
    resp
}

/// Binding errors.
#[derive(Debug, thiserror::Error)]
pub enum BindError {
    #[error("{0}: the picker serves on loopback (127.0.0.1 or ::1) only, never another interface")]
    NotLoopback(SocketAddr),
    #[error("cannot listen on {addr}: {source}")]
    Io {
        addr: SocketAddr,
        source: std::io::Error,
    },
}

/// Binds `addr`, which must be a loopback address.
pub(crate) fn bind_loopback(addr: SocketAddr) -> Result<std::net::TcpListener, BindError> {
    if !addr.ip().is_loopback() {
        return Err(BindError::NotLoopback(addr));
    }
    let l = std::net::TcpListener::bind(addr).map_err(|source| BindError::Io { addr, source })?;
    l.set_nonblocking(true)
        .map_err(|source| BindError::Io { addr, source })?;
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn headers(pairs: &[(&'static str, &str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.insert(*k, HeaderValue::from_str(v).expect("header"));
        }
        h
    }

    #[test]
    fn token_host_and_origin_are_all_required() {
        let g = Guard {
            token: "abc".into(),
            port: 8080,
        };
        let host = ("host", "127.0.0.1:8080");
        assert!(g.check(&headers(&[host]), Some("token=abc")).is_ok());
        assert!(
            g.check(&headers(&[host, ("x-packmap-token", "abc")]), None)
                .is_ok()
        );
        assert!(g.check(&headers(&[host]), None).is_err());
        assert!(g.check(&headers(&[host]), Some("token=abd")).is_err());
        assert!(
            g.check(
                &headers(&[("host", "evil.example:8080")]),
                Some("token=abc")
            )
            .is_err()
        );
        assert!(
            g.check(&headers(&[("host", "127.0.0.1:9999")]), Some("token=abc"))
                .is_err()
        );
        assert!(
            g.check(
                &headers(&[host, ("origin", "http://evil.example")]),
                Some("token=abc")
            )
            .is_err()
        );
        assert!(
            g.check(
                &headers(&[host, ("origin", "http://127.0.0.1:8080")]),
                Some("token=abc")
            )
            .is_ok()
        );
        assert!(
            g.check(
                &headers(&[host, ("sec-fetch-site", "cross-site")]),
                Some("token=abc")
            )
            .is_err()
        );
    }

    #[test]
    fn refuses_to_bind_other_interfaces() {
        let e = bind_loopback("0.0.0.0:0".parse().expect("addr")).expect_err("not loopback");
        assert!(e.to_string().contains("loopback"));
        assert!(bind_loopback("127.0.0.1:0".parse().expect("addr")).is_ok());
    }
}
