//! The little HTTP/1.1 the live map needs: one `GET` or `HEAD` per connection, its request head
//! read within [`MAX_HEAD_BYTES`] and a time bound, the response closing the connection (the
//! event stream stays open until either side leaves).

use std::io::{self, Read, Write};

/// The longest request head read (request line and headers), bytes: browsers send under 2 KB.
pub const MAX_HEAD_BYTES: usize = 8 * 1024;

/// The request methods served.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Get,
    /// As `Get`, without the body.
    Head,
}

/// A request: its method and path (the query string removed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Request {
    pub method: Method,
    pub path: String,
}

/// Why a request was not served, with the status it is answered with.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum BadRequest {
    #[error("431 the request head is over {MAX_HEAD_BYTES} bytes")]
    TooLarge,
    #[error("405 method `{0}`: only GET and HEAD are served")]
    Method(String),
    #[error("400 {0}")]
    Malformed(String),
    /// The client closed or stalled before sending a whole head (no answer is sent).
    #[error("the client sent no whole request: {0}")]
    Gone(String),
}

impl BadRequest {
    /// The status line's code and reason.
    pub fn status(&self) -> Option<(u16, &'static str)> {
        match self {
            BadRequest::TooLarge => Some((431, "Request Header Fields Too Large")),
            BadRequest::Method(_) => Some((405, "Method Not Allowed")),
            BadRequest::Malformed(_) => Some((400, "Bad Request")),
            BadRequest::Gone(_) => None,
        }
    }
}

/// Reads one request head from `stream` (whose read timeout bounds the wait).
pub fn read_request(stream: &mut impl Read) -> Result<Request, BadRequest> {
    let mut head = Vec::with_capacity(1024);
    let mut chunk = [0u8; 1024];
    let end = loop {
        if let Some(i) = head.windows(4).position(|w| w == b"\r\n\r\n") {
            break i;
        }
        if head.len() > MAX_HEAD_BYTES {
            return Err(BadRequest::TooLarge);
        }
        match stream.read(&mut chunk) {
            Ok(0) => return Err(BadRequest::Gone("closed".into())),
            Ok(n) => head.extend_from_slice(&chunk[..n]),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(BadRequest::Gone(e.to_string())),
        }
    };
    if end > MAX_HEAD_BYTES {
        return Err(BadRequest::TooLarge);
    }
    let text = std::str::from_utf8(&head[..end])
        .map_err(|_| BadRequest::Malformed("the request head is not UTF-8".into()))?;
    let line = text.lines().next().unwrap_or_default();
    let mut parts = line.split(' ');
    let (method, target, version) = (parts.next(), parts.next(), parts.next());
    let (Some(method), Some(target), Some(version), None) = (method, target, version, parts.next())
    else {
        return Err(BadRequest::Malformed(format!(
            "request line `{}` is not METHOD PATH VERSION",
            line.chars().take(80).collect::<String>()
        )));
    };
    if !version.starts_with("HTTP/1.") {
        return Err(BadRequest::Malformed(format!(
            "version `{}`: HTTP/1.x only",
            version.chars().take(20).collect::<String>()
        )));
    }
    let method = match method {
        "GET" => Method::Get,
        "HEAD" => Method::Head,
        m => return Err(BadRequest::Method(m.chars().take(20).collect())),
    };
    if !target.starts_with('/') {
        return Err(BadRequest::Malformed("the path must start with /".into()));
    }
    let path = target.split(['?', '#']).next().unwrap_or("/").to_string();
    Ok(Request { method, path })
}

/// Writes a whole response that closes the connection; `head_only` leaves the body out (HEAD).
pub fn respond(
    stream: &mut impl Write,
    status: (u16, &str),
    headers: &[(&str, &str)],
    body: &[u8],
    head_only: bool,
) -> io::Result<()> {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Length: {}\r\nConnection: close\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n",
        status.0,
        status.1,
        body.len()
    );
    for (k, v) in headers {
        head.push_str(k);
        head.push_str(": ");
        head.push_str(v);
        head.push_str("\r\n");
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    if !head_only {
        stream.write_all(body)?;
    }
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &[u8]) -> Result<Request, BadRequest> {
        read_request(&mut &s[..])
    }

    #[test]
    fn requests_parse_with_their_method_and_path_and_bad_ones_name_why() {
        let r = parse(b"GET /aircraft.json?x=1 HTTP/1.1\r\nHost: a\r\n\r\n").unwrap();
        assert_eq!((r.method, r.path.as_str()), (Method::Get, "/aircraft.json"));
        let r = parse(b"HEAD / HTTP/1.0\r\n\r\n").unwrap();
        assert_eq!(r.method, Method::Head);
        assert_eq!(
            parse(b"POST / HTTP/1.1\r\n\r\n"),
            Err(BadRequest::Method("POST".into()))
        );
        assert!(matches!(
            parse(b"GET / SPDY/3\r\n\r\n"),
            Err(BadRequest::Malformed(_))
        ));
        assert!(matches!(
            parse(b"GET http://x/ HTTP/1.1\r\n\r\n"),
            Err(BadRequest::Malformed(_))
        ));
        assert!(matches!(
            parse(b"GET / HTTP/1.1\r\nHost"),
            Err(BadRequest::Gone(_))
        ));
        let mut big = b"GET / HTTP/1.1\r\n".to_vec();
        big.extend(std::iter::repeat_n(b'a', MAX_HEAD_BYTES + 10));
        big.extend(b"\r\n\r\n");
        assert_eq!(parse(&big), Err(BadRequest::TooLarge));
        assert!(matches!(
            parse(b"\xff\xfe / HTTP/1.1\r\n\r\n"),
            Err(BadRequest::Malformed(_))
        ));
    }
}
