//! The stdio transport: LSP base-protocol frames read and written here
//! rather than by `lsp-server`, whose reader ends the connection on the
//! first malformed frame and allocates whatever `Content-Length` claims.
//!
//! A frame that cannot be read is logged to stderr and skipped: bad JSON,
//! invalid UTF-8, a JSON value that is not a message, a missing or
//! unparsable `Content-Length`. A body over [`MAX_BODY`] is discarded as it
//! arrives, never buffered; a body is read into memory only as its bytes
//! arrive. A request whose `id` is usable but whose shape is not is answered
//! with `InvalidRequest`. Ids outside `lsp-server`'s `i32` (`2147483648`,
//! `1.5`) travel inside as tagged strings and are written back as the
//! number the client sent.
//!
//! A frame whose length lies swallows the start of the next ones. Valid
//! JSON cannot hold `Content-Length: N` followed by a blank CRLF line (a
//! string cannot hold a raw CR or LF), so such a header found inside a body
//! that does not parse, or inside a body being discarded, is where reading
//! resumes.

use std::io::{self, BufRead, Read, Write};
use std::thread;

use crossbeam_channel::{unbounded, Sender};
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use serde_json::Value;

/// The largest message body read (a 5 MB shader is about 5 MB of JSON).
pub const MAX_BODY: u64 = 64 << 20;

/// The longest header line kept; longer ones are skipped in pieces.
const MAX_HEADER_LINE: usize = 8 << 10;

/// Marks a numeric id that `RequestId` cannot hold; the rest is its JSON.
const NUMBER_ID: &str = "\u{1}rtsl-number-id:";

/// What one frame of the input held.
#[derive(Debug)]
pub enum Frame {
    Message(Message),
    /// A frame that was skipped, and why (for the log).
    Skipped(String),
    /// A request that could not be read but whose id could: it gets an
    /// `InvalidRequest` answer.
    Invalid(RequestId, String),
}

/// A reader with bytes pushed back in front of it (for resynchronising).
pub struct Input<R> {
    pending: Vec<u8>,
    at: usize,
    inner: R,
}

impl<R: BufRead> Input<R> {
    pub fn new(inner: R) -> Input<R> {
        Input { pending: Vec::new(), at: 0, inner }
    }

    fn unread(&mut self, bytes: &[u8]) {
        let mut v = bytes.to_vec();
        v.extend_from_slice(&self.pending[self.at..]);
        self.pending = v;
        self.at = 0;
    }
}

impl<R: BufRead> Read for Input<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = {
            let avail = self.fill_buf()?;
            let n = avail.len().min(buf.len());
            buf[..n].copy_from_slice(&avail[..n]);
            n
        };
        self.consume(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Input<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.at < self.pending.len() {
            return Ok(&self.pending[self.at..]);
        }
        self.inner.fill_buf()
    }

    fn consume(&mut self, n: usize) {
        if self.at < self.pending.len() {
            self.at = (self.at + n).min(self.pending.len());
            if self.at == self.pending.len() {
                self.pending.clear();
                self.at = 0;
            }
        } else {
            self.inner.consume(n);
        }
    }
}

/// Where a `Content-Length: N\r\n` header line ending a header block
/// (`\r\n\r\n`) starts in `bytes`, if one does.
fn find_header(bytes: &[u8]) -> Option<usize> {
    const NAME: &[u8] = b"content-length:";
    let mut from = 0;
    // Header blocks end in a blank line, which compact JSON never holds.
    while let Some(end) = bytes[from..].windows(4).position(|w| w == b"\r\n\r\n").map(|i| i + from) {
        let lo = end.saturating_sub(1024);
        let block = &bytes[lo..end];
        let at = (0..block.len().saturating_sub(NAME.len() - 1))
            .rev()
            .find(|&i| block[i..i + NAME.len()].eq_ignore_ascii_case(NAME));
        if let Some(i) = at {
            let rest = &block[i + NAME.len()..];
            let line = &rest[..rest.iter().position(|&b| b == b'\r').unwrap_or(rest.len())];
            let value = line.trim_ascii();
            if !value.is_empty() && value.iter().all(u8::is_ascii_digit) {
                return Some(lo + i);
            }
        }
        from = end + 1;
    }
    None
}

/// Whether `tail` is the start of a `Content-Length: N` header line cut
/// short (a length that lied ended the body inside the next header).
fn is_cut_header(tail: &[u8]) -> bool {
    const NAME: &[u8] = b"content-length:";
    if tail.is_empty() {
        return false;
    }
    if tail.len() <= NAME.len() {
        return NAME[..tail.len()].eq_ignore_ascii_case(tail);
    }
    if !tail[..NAME.len()].eq_ignore_ascii_case(NAME) {
        return false;
    }
    let rest = tail[NAME.len()..].trim_ascii_start();
    let digits = rest.iter().take_while(|b| b.is_ascii_digit()).count();
    matches!(&rest[digits..], b"" | b"\r" | b"\r\n" | b"\r\n\r")
}

/// Discards `len` bytes, or up to a frame header found among them (pushed
/// back); how many were discarded.
fn discard<R: BufRead>(r: &mut Input<R>, len: u64) -> io::Result<u64> {
    // The last bytes seen, so that a header split between reads is found.
    let mut window: Vec<u8> = Vec::new();
    let mut done = 0u64;
    while done < len {
        let chunk = {
            let buf = r.fill_buf()?;
            if buf.is_empty() {
                break;
            }
            let n = buf.len().min((len - done) as usize);
            buf[..n].to_vec()
        };
        r.consume(chunk.len());
        let keep = window.len();
        window.extend_from_slice(&chunk);
        if let Some(at) = find_header(&window) {
            let tail = window[at..].to_vec();
            r.unread(&tail);
            return Ok(done + (at as u64).saturating_sub(keep as u64));
        }
        done += chunk.len() as u64;
        let cut = window.len().saturating_sub(2048);
        window.drain(..cut);
    }
    Ok(done)
}

/// Reads the next frame; `None` at the end of the input.
pub fn read_frame<R: BufRead>(r: &mut Input<R>) -> io::Result<Option<Frame>> {
    let mut length: Option<Result<u64, String>> = None;
    let mut saw_header = false;
    loop {
        let Some(line) = read_header_line(r)? else {
            return Ok(if saw_header { Some(Frame::Skipped("the input ended inside a header".into())) } else { None });
        };
        let line = line.trim_end_matches(['\r', '\n']);
        if line.is_empty() {
            if !saw_header {
                continue; // stray blank lines between frames
            }
            break;
        }
        saw_header = true;
        // A frame whose body was not where its header said leaves text
        // before the next header: resynchronise on the header's name.
        let start = find_ascii_case_insensitive(line, "content-length:");
        if let Some(at) = start {
            let value = line[at + "content-length:".len()..].trim();
            length = Some(value.parse::<u64>().map_err(|_| format!("bad Content-Length `{}`", clip(value))));
        }
    }
    let len = match length {
        None => return Ok(Some(Frame::Skipped("a frame without Content-Length".into()))),
        Some(Err(why)) => return Ok(Some(Frame::Skipped(why))),
        Some(Ok(n)) => n,
    };
    if len > MAX_BODY {
        let skipped = discard(r, len)?;
        return Ok(Some(Frame::Skipped(format!(
            "a body of {len} bytes is over the {MAX_BODY}-byte limit ({skipped} bytes discarded)"
        ))));
    }
    // Read as bytes arrive; a frame header among them means the length
    // lied and the body ended before it (the client may be waiting for an
    // answer before it sends more).
    let mut body = Vec::new();
    while (body.len() as u64) < len {
        let n = {
            let buf = r.fill_buf()?;
            if buf.is_empty() {
                break;
            }
            let n = buf.len().min((len - body.len() as u64) as usize);
            body.extend_from_slice(&buf[..n]);
            n
        };
        r.consume(n);
        let from = body.len().saturating_sub(n + 1100);
        if let Some(at) = find_header(&body[from..]).map(|i| i + from) {
            r.unread(&body[at..]);
            body.truncate(at);
            break;
        }
    }
    // A length that overran: what follows the body's first JSON value is
    // the start of the next frame.
    let mut values = serde_json::Deserializer::from_slice(&body).into_iter::<Value>();
    if let Some(Ok(_)) = values.next() {
        let end = values.byte_offset();
        if body[end..].iter().any(|b| !b.is_ascii_whitespace()) {
            r.unread(&body[end..]);
            body.truncate(end);
        }
    }
    let frame = parse(&body);
    if let Frame::Skipped(_) = frame {
        let from = body.len().saturating_sub(40);
        if let Some(at) = (from..body.len()).find(|&i| is_cut_header(&body[i..])) {
            r.unread(&body[at..]);
        }
    }
    match frame {
        Frame::Skipped(why) if (body.len() as u64) < len => {
            Ok(Some(Frame::Skipped(format!("{why}; the {len}-byte body ended after {} bytes", body.len()))))
        }
        frame => Ok(Some(frame)),
    }
}

/// One header line, at most [`MAX_HEADER_LINE`] bytes (the rest of a longer
/// line is dropped); `None` at the end of the input.
fn read_header_line<R: BufRead>(r: &mut Input<R>) -> io::Result<Option<String>> {
    let mut line = Vec::new();
    loop {
        let buf = r.fill_buf()?;
        if buf.is_empty() {
            return Ok(if line.is_empty() { None } else { Some(String::from_utf8_lossy(&line).into_owned()) });
        }
        let (take, done) = match buf.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (buf.len(), false),
        };
        let room = MAX_HEADER_LINE.saturating_sub(line.len());
        line.extend_from_slice(&buf[..take.min(room)]);
        r.consume(take);
        if done {
            return Ok(Some(String::from_utf8_lossy(&line).into_owned()));
        }
    }
}

fn find_ascii_case_insensitive(hay: &str, needle: &str) -> Option<usize> {
    hay.to_ascii_lowercase().find(needle)
}

/// At most 40 characters of `s`, for log lines.
fn clip(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if out.len() < s.len() {
        out.push('…');
    }
    out.escape_debug().to_string()
}

/// A message from a frame's body.
pub fn parse(body: &[u8]) -> Frame {
    let value: Value = match serde_json::from_slice(body) {
        Ok(v) => v,
        Err(e) => return Frame::Skipped(format!("not JSON ({e})")),
    };
    let Value::Object(mut obj) = value else {
        return Frame::Skipped("a JSON value that is not an object (batches are not part of LSP)".into());
    };
    let id = match obj.remove("id") {
        None | Some(Value::Null) => None,
        Some(v) => match id_from_json(&v) {
            Some(id) => Some(id),
            None => return Frame::Skipped(format!("an id that is neither a number nor a string: {v}")),
        },
    };
    let params = obj.remove("params").unwrap_or(Value::Null);
    match (obj.remove("method"), id) {
        (Some(Value::String(method)), Some(id)) => Frame::Message(Message::Request(Request { id, method, params })),
        (Some(Value::String(method)), None) => Frame::Message(Message::Notification(Notification { method, params })),
        (Some(m), Some(id)) => Frame::Invalid(id, format!("the method is not a string: {m}")),
        (Some(m), None) => Frame::Skipped(format!("a notification whose method is not a string: {m}")),
        (None, Some(id)) => {
            let error = obj.remove("error");
            let result = obj.remove("result");
            let response_result = match (result, error) {
                (_, Some(e)) => match serde_json::from_value(e) {
                    Ok(e) => Err(e),
                    Err(_) => return Frame::Skipped("a response whose error is malformed".into()),
                },
                (r, None) => Ok(r.unwrap_or(Value::Null)),
            };
            Frame::Message(Message::Response(Response { id, response_result }))
        }
        (None, None) => Frame::Skipped("an object that is neither a request, a notification nor a response".into()),
    }
}

/// An id as the server holds it (see the module's notes on ids).
pub fn id_from_json(v: &Value) -> Option<RequestId> {
    match v {
        Value::String(s) => Some(RequestId::from(s.clone())),
        Value::Number(n) => match n.as_i64().and_then(|x| i32::try_from(x).ok()) {
            Some(x) => Some(RequestId::from(x)),
            None => Some(RequestId::from(format!("{NUMBER_ID}{n}"))),
        },
        _ => None,
    }
}

/// The JSON text of a message as the client must see it: `jsonrpc` added,
/// tagged numeric ids restored.
pub fn to_json(m: &Message) -> String {
    let id = match m {
        Message::Request(r) => Some(&r.id),
        Message::Response(r) => Some(&r.id),
        Message::Notification(_) => None,
    };
    let tagged = id
        .and_then(|i| serde_json::to_value(i).ok())
        .is_some_and(|v| v.as_str().is_some_and(|s| s.starts_with(NUMBER_ID)));
    if !tagged {
        // A message is a JSON object: `jsonrpc` goes in front of its fields.
        let body = serde_json::to_string(m).unwrap_or_default();
        return match body.strip_prefix('{') {
            Some("}") => r#"{"jsonrpc":"2.0"}"#.to_string(),
            Some(rest) => format!(r#"{{"jsonrpc":"2.0",{rest}"#),
            None => body,
        };
    }
    let mut v = serde_json::to_value(m).unwrap_or(Value::Null);
    if let Value::Object(obj) = &mut v {
        obj.insert("jsonrpc".into(), Value::from("2.0"));
        if let Some(Value::String(s)) = obj.get("id") {
            if let Some(n) = s.strip_prefix(NUMBER_ID).and_then(|n| serde_json::from_str::<Value>(n).ok()) {
                obj.insert("id".into(), n);
            }
        }
    }
    v.to_string()
}

/// Writes one frame.
pub fn write_frame(w: &mut impl Write, m: &Message) -> io::Result<()> {
    let text = to_json(m);
    write!(w, "Content-Length: {}\r\n\r\n{text}", text.len())?;
    w.flush()
}

/// The reader and writer threads of [`stdio`].
pub struct Threads {
    reader: thread::JoinHandle<()>,
    writer: thread::JoinHandle<io::Result<()>>,
}

impl Threads {
    /// Waits for the writer to drain (the connection must be dropped
    /// first). The reader may still be blocked on standard input; the
    /// process exits without waiting for it.
    pub fn join(self) -> io::Result<()> {
        drop(self.reader);
        self.writer.join().unwrap_or_else(|_| Err(io::Error::other("the writer thread panicked")))
    }
}

/// A connection over standard input and output.
pub fn stdio() -> (Connection, Threads) {
    let (to_client, outgoing) = unbounded::<Message>();
    let (incoming, from_client) = unbounded::<Message>();
    let writer = thread::spawn(move || {
        let mut out = io::stdout().lock();
        for m in outgoing {
            write_frame(&mut out, &m)?;
        }
        Ok(())
    });
    let answer = to_client.clone();
    let reader = thread::spawn(move || read_loop(&mut Input::new(io::stdin().lock()), &incoming, &answer));
    (Connection { sender: to_client, receiver: from_client }, Threads { reader, writer })
}

/// Reads frames into `incoming` until the input ends or `exit` arrives.
pub fn read_loop<R: BufRead>(r: &mut Input<R>, incoming: &Sender<Message>, answer: &Sender<Message>) {
    loop {
        match read_frame(r) {
            Ok(None) => return,
            Err(e) => {
                eprintln!("rtsl lsp: reading the input failed: {e}");
                return;
            }
            Ok(Some(Frame::Skipped(why))) => eprintln!("rtsl lsp: skipped a message: {why}"),
            Ok(Some(Frame::Invalid(id, why))) => {
                eprintln!("rtsl lsp: invalid request: {why}");
                let resp = Response::new_err(id, ErrorCode::InvalidRequest as i32, why);
                let _ = answer.send(Message::Response(resp));
            }
            Ok(Some(Frame::Message(m))) => {
                let exit = matches!(&m, Message::Notification(n) if n.method == "exit");
                if incoming.send(m).is_err() || exit {
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<Frame> {
        let mut r = Input::new(io::BufReader::with_capacity(7, input));
        std::iter::from_fn(|| read_frame(&mut r).unwrap()).collect()
    }

    fn framed(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    fn is_message(f: &Frame, method: &str) -> bool {
        matches!(f, Frame::Message(Message::Notification(n)) if n.method == method)
            || matches!(f, Frame::Message(Message::Request(r)) if r.method == method)
    }

    #[test]
    fn a_bad_frame_is_skipped_and_the_next_one_read() {
        let good = framed(r#"{"jsonrpc":"2.0","method":"initialized","params":{}}"#);
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (framed("{not json").into_bytes(), "not JSON"),
            (framed("[1, 2]").into_bytes(), "not an object"),
            (framed("").into_bytes(), "not JSON"),
            (b"Content-Length: 4\r\n\r\n\"\xff\xfe\"".to_vec(), "not JSON"),
            (b"Content-Length: x\r\n\r\n".to_vec(), "bad Content-Length"),
            (b"Content-Type: a\r\n\r\n".to_vec(), "without Content-Length"),
            (b"Content-Length: 99999999999\r\n\r\n".to_vec(), "over the"),
        ];
        for (bad, why) in cases {
            let mut input = bad.clone();
            input.extend_from_slice(good.as_bytes());
            let got = frames(&input);
            assert!(
                matches!(&got[0], Frame::Skipped(w) if w.contains(why)),
                "{:?}: {got:?}",
                String::from_utf8_lossy(&bad)
            );
            assert!(is_message(&got[1], "initialized"), "{:?}: {got:?}", String::from_utf8_lossy(&bad));
        }
    }

    #[test]
    fn a_huge_length_allocates_only_what_arrives() {
        // 1e9 claimed, 10 bytes sent: the body read ends with the input.
        let got = frames(b"Content-Length: 1000000000\r\n\r\n0123456789");
        assert!(matches!(&got[0], Frame::Skipped(w) if w.contains("over the")), "{got:?}");
        let got = frames(b"Content-Length: 1000\r\n\r\n{}");
        assert!(matches!(&got[0], Frame::Skipped(w) if w.contains("ended after 2 bytes")), "{got:?}");
        let got = frames(b"Content-Length: 1000\r\n\r\n{\"a\"");
        assert!(matches!(&got[0], Frame::Skipped(w) if w.contains("ended after 4 bytes")), "{got:?}");
    }

    #[test]
    fn a_body_shorter_than_its_length_resynchronises() {
        // The first body is shorter than claimed: it runs into the next
        // frame, which is read all the same.
        let a = r#"{"jsonrpc":"2.0","method":"a"}"#;
        let b = framed(r#"{"jsonrpc":"2.0","method":"b"}"#);
        let c = framed(r#"{"jsonrpc":"2.0","method":"c"}"#);
        for extra in [10, 40, 1000] {
            let input = format!("Content-Length: {}\r\n\r\n{a}{b}{c}", a.len() + extra);
            let got = frames(input.as_bytes());
            assert!(["a", "b", "c"].iter().zip(&got).all(|(m, f)| is_message(f, m)), "{extra}: {got:?}");
        }
        // Over the limit: the body is dropped up to the next header.
        let input = format!("Content-Length: {}\r\n\r\n{a}{b}{c}", 100 << 20);
        let got = frames(input.as_bytes());
        assert!(matches!(&got[0], Frame::Skipped(_)), "{got:?}");
        assert!(is_message(&got[1], "b") && is_message(&got[2], "c"), "{got:?}");
        // A length that ends the body inside the next header.
        for cut in 1..b.find('{').unwrap_or(1) {
            let input = format!("Content-Length: {}\r\n\r\n{{\"x{b}{c}", 2 + cut);
            let got = frames(input.as_bytes());
            assert!(is_message(&got[1], "b") && is_message(&got[2], "c"), "{cut}: {got:?}");
        }
        // Garbage where a body should be, then a frame.
        let input = format!("Content-Length: 60\r\n\r\n@@@@{b}{c}");
        let got = frames(input.as_bytes());
        assert!(matches!(&got[0], Frame::Skipped(_)), "{got:?}");
        assert!(is_message(&got[1], "b") && is_message(&got[2], "c"), "{got:?}");
    }

    #[test]
    fn ids_outside_i32_and_strings_are_answered_as_sent() {
        for id in ["2147483648", "-9007199254740993", "1.5", "\"abc\"", "7"] {
            let body = format!(r#"{{"jsonrpc":"2.0","id":{id},"method":"x"}}"#);
            let Frame::Message(Message::Request(r)) = parse(body.as_bytes()) else { panic!("{body}") };
            let resp = Message::Response(Response::new_ok(r.id, ()));
            let out: Value = serde_json::from_str(&to_json(&resp)).unwrap();
            assert_eq!(out["id"].to_string(), id, "{out}");
            assert_eq!(out["jsonrpc"], "2.0");
        }
    }

    #[test]
    fn a_request_with_a_bad_method_is_answered_invalid() {
        let got = parse(br#"{"jsonrpc":"2.0","id":3,"method":7}"#);
        assert!(matches!(got, Frame::Invalid(ref id, _) if *id == RequestId::from(3)), "{got:?}");
        let got = parse(br#"{"jsonrpc":"2.0","id":{"a":1},"method":"x"}"#);
        assert!(matches!(got, Frame::Skipped(_)), "{got:?}");
    }

    #[test]
    fn responses_and_header_case_are_read() {
        let got = frames(
            framed(r#"{"jsonrpc":"2.0","id":1,"result":[1]}"#).replace("Content-Length", "content-length").as_bytes(),
        );
        assert!(
            matches!(&got[0], Frame::Message(Message::Response(r)) if r.response_result.as_ref().ok() == Some(&serde_json::json!([1]))),
            "{got:?}"
        );
        let got = frames(framed(r#"{"jsonrpc":"2.0","id":1,"error":{"code":1,"message":"m"}}"#).as_bytes());
        assert!(matches!(&got[0], Frame::Message(Message::Response(r)) if r.response_result.is_err()), "{got:?}");
    }
}
