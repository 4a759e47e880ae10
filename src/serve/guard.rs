//! Who may use the status page, and what every answer says about itself.
//!
//! * The token: `?token=` on the URL `serve` prints, a cookie set from it, or an
//!   `Authorization: Bearer` header (scripts). A GET with a right `?token=` sets the cookie
//!   (`aor_token_<port>`, `HttpOnly`, `SameSite=Strict`, `Path=/`; the port is the one the
//!   browser sees, so two `serve`s on one host keep their own) and is redirected to the
//!   same URL without it: links, forms, redirects and the browser's history never carry it.
//! * A state change (any method but GET and HEAD) must come from the page itself: its
//!   `Origin` (or, without one, its `Referer`) must name the request's own `Host` (what the
//!   browser connected to, which behind `ssh -L` is not the server's address). A request
//!   with neither is not a browser's form (browsers send `Origin` with every POST): it is
//!   let through only with the token in the `Authorization` header, never on the cookie
//!   alone.
//! * Every answer, refusals included, forbids framing (`X-Frame-Options: DENY`,
//!   `frame-ancestors 'none'`), content sniffing, and referrers to other sites
//!   (`Referrer-Policy: same-origin`).

use axum::extract::{Request, State};
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use percent_encoding::{NON_ALPHANUMERIC, percent_decode_str, utf8_percent_encode};
use std::sync::Arc;

/// The token every request must carry.
#[derive(Clone)]
pub struct Token(pub Arc<String>);

/// Where a request's token came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    Query,
    Cookie,
    Header,
}

/// The token as it goes into a URL's query (`&`, `+`, `%`, spaces and all encoded).
pub fn query_value(token: &str) -> String {
    form_urlencoded::byte_serialize(token.as_bytes()).collect()
}

/// The cookie's name for a request that came in on `headers`' `Host`.
pub fn cookie_name(headers: &HeaderMap) -> String {
    format!("aor_token_{}", host_port(host(headers).unwrap_or_default()))
}

/// The middleware: checks the token and the origin, sets the cookie, and adds the
/// headers every answer carries.
pub async fn guard(State(token): State<Token>, request: Request, next: Next) -> Response {
    let mut response = match admit(&token.0, &request) {
        Ok(None) => next.run(request).await,
        Ok(Some(redirect)) => redirect,
        Err((code, why)) => (
            code,
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            why,
        )
            .into_response(),
    };
    protect(response.headers_mut());
    response
}

/// The headers of every answer.
pub fn protect(headers: &mut HeaderMap) {
    for (name, value) in [
        ("x-frame-options", "DENY"),
        ("content-security-policy", "frame-ancestors 'none'"),
        ("x-content-type-options", "nosniff"),
        // Not `no-referrer`: under it a browser sends `Origin: null` with the page's own
        // forms, which the same-origin rule must refuse. No URL carries the token.
        ("referrer-policy", "same-origin"),
    ] {
        headers.insert(name, HeaderValue::from_static(value));
    }
}

type Refusal = (StatusCode, String);

/// `Ok(None)`: on to the page; `Ok(Some(r))`: answer `r` (the redirect that sets the
/// cookie); `Err`: refused.
fn admit(token: &str, request: &Request) -> Result<Option<Response>, Refusal> {
    let headers = request.headers();
    let query = request.uri().query().unwrap_or("");
    let in_query = form_urlencoded::parse(query.as_bytes())
        .find(|(k, _)| k == "token")
        .map(|(_, v)| v.into_owned());
    let cookie = cookie_value(headers, &cookie_name(headers));
    let bearer = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::to_string);
    let right = |t: &Option<String>| {
        t.as_ref()
            .is_some_and(|t| constant_time_eq(t.as_bytes(), token.as_bytes()))
    };
    let source = if in_query.is_some() {
        // A token in the URL is what the user meant: a wrong one is refused, whatever
        // cookie the browser still has.
        right(&in_query).then_some(Source::Query)
    } else if right(&bearer) {
        Some(Source::Header)
    } else if right(&cookie) {
        Some(Source::Cookie)
    } else {
        None
    };
    let Some(source) = source else {
        return Err((
            StatusCode::UNAUTHORIZED,
            "this page needs the access token that `aor-campaign serve` printed: open the URL it printed (?token=...), or send the header `Authorization: Bearer TOKEN`".into(),
        ));
    };
    let method = request.method();
    if method != Method::GET && method != Method::HEAD {
        same_origin(headers, source)?;
        return Ok(None);
    }
    if source == Source::Query {
        return Ok(Some(set_cookie_and_redirect(request, token)));
    }
    Ok(None)
}

/// A state change must name the page's own host in `Origin` (or `Referer`).
fn same_origin(headers: &HeaderMap, source: Source) -> Result<(), Refusal> {
    let forbidden = |why: String| Err((StatusCode::FORBIDDEN, why));
    let Some(host) = host(headers) else {
        return forbidden("a request that changes something needs a Host header".into());
    };
    let origin = headers.get(header::ORIGIN).and_then(|v| v.to_str().ok());
    let referer = headers.get(header::REFERER).and_then(|v| v.to_str().ok());
    let (what, claimed) = match (origin, referer) {
        (Some(o), _) => ("Origin", o),
        (None, Some(r)) => ("Referer", r),
        (None, None) if source == Source::Header => return Ok(()),
        (None, None) => {
            return forbidden(
                "a request that changes something needs an Origin or Referer header naming this page (a script: send the token as `Authorization: Bearer TOKEN`)".into(),
            );
        }
    };
    match authority(claimed) {
        Some(a) if a.eq_ignore_ascii_case(host) => Ok(()),
        _ => forbidden(format!(
            "refused: the request comes from {claimed} ({what}), not from this page (http://{host}); the controls work only from the status page itself"
        )),
    }
}

/// The host and port of an `http(s)://host[:port][/...]` origin or URL.
fn authority(url: &str) -> Option<&str> {
    let rest = url
        .strip_prefix("http://")
        .or_else(|| url.strip_prefix("https://"))?;
    let end = rest.find(['/', '?', '#']).unwrap_or(rest.len());
    Some(&rest[..end]).filter(|a| !a.is_empty())
}

fn host(headers: &HeaderMap) -> Option<&str> {
    headers.get(header::HOST).and_then(|v| v.to_str().ok())
}

/// The port of a `Host` value (80 when it names none).
fn host_port(host: &str) -> u16 {
    let after_v6 = host.rfind(']').map_or(0, |i| i + 1);
    host[after_v6..]
        .rsplit_once(':')
        .and_then(|(_, p)| p.parse().ok())
        .unwrap_or(80)
}

/// The (decoded) value of cookie `name`.
fn cookie_value(headers: &HeaderMap, name: &str) -> Option<String> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(';'))
        .filter_map(|pair| pair.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| percent_decode_str(v).decode_utf8_lossy().into_owned())
}

/// 303 to the same path and query without `token`, setting the cookie.
fn set_cookie_and_redirect(request: &Request, token: &str) -> Response {
    let uri = request.uri();
    let kept: Vec<(String, String)> = form_urlencoded::parse(uri.query().unwrap_or("").as_bytes())
        .filter(|(k, _)| k != "token")
        .map(|(k, v)| (k.into_owned(), v.into_owned()))
        .collect();
    let mut location = uri.path().to_string();
    if !kept.is_empty() {
        let query = form_urlencoded::Serializer::new(String::new())
            .extend_pairs(kept)
            .finish();
        location = format!("{location}?{query}");
    }
    let cookie = format!(
        "{}={}; HttpOnly; SameSite=Strict; Path=/",
        cookie_name(request.headers()),
        utf8_percent_encode(token, NON_ALPHANUMERIC)
    );
    let mut response = StatusCode::SEE_OTHER.into_response();
    let headers = response.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&location) {
        headers.insert(header::LOCATION, v);
    }
    if let Ok(v) = HeaderValue::from_str(&cookie) {
        headers.insert(header::SET_COOKIE, v);
    }
    response
}

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn authorities_ports_and_query_values() {
        assert_eq!(authority("http://127.0.0.1:9080"), Some("127.0.0.1:9080"));
        assert_eq!(
            authority("https://localhost:9081/run/3?x=1"),
            Some("localhost:9081")
        );
        assert_eq!(authority("null"), None);
        assert_eq!(authority("file:///tmp/x.html"), None);
        assert_eq!(host_port("127.0.0.1:9080"), 9080);
        assert_eq!(host_port("[::1]:8080"), 8080);
        assert_eq!(host_port("[::1]"), 80);
        assert_eq!(host_port("example.org"), 80);
        assert_eq!(query_value("a&b+c d%e"), "a%26b%2Bc+d%25e");
    }
}
