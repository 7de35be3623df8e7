//! The static server of `neurogen serve` and of `--serve-web`'s viewer: hyper on a tokio runtime
//! of the server's own thread, a task per connection, so that a client that stalls holds up only
//! itself. It answers GET and HEAD from a browser on this machine (the Host must name it: a page
//! elsewhere cannot reach it by rebinding its own name to 127.0.0.1), bounds a request's line and
//! headers, closes a connection that moves no byte for a while, and stops at once when dropped,
//! whatever its clients do.

use std::convert::Infallible;
use std::io;
use std::net::{Ipv4Addr, TcpListener};
use std::path::{Component, Path, PathBuf};
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use http_body_util::{BodyExt, Empty, Full, combinators::BoxBody};
use hyper::body::{Bytes, Frame, Incoming};
use hyper::header::{self, HeaderValue};
use hyper::{Method, Request, Response, StatusCode};
use hyper_util::rt::{TokioIo, TokioTimer};
use re_web_viewer_server::WebViewerData;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};

/// Seconds a connection may go without a byte read or written before it is closed: a slow
/// download that keeps moving (the viewer's 42 MB through a tunnel) goes on, a stalled one goes.
pub const IDLE_TIMEOUT_SECS: u64 = 30;
/// The most a request's line and headers may hold, in bytes; more is answered 431 and closed.
pub const MAX_HEAD_BYTES: usize = 16 * 1024;
/// The names a request's Host may give, with any port: this machine's, as a browser at the end
/// of an `ssh -L` tunnel names it.
const LOCAL_HOSTS: [&str; 3] = ["localhost", "127.0.0.1", "[::1]"];
/// How long a stopped server waits for its file reads under way before it lets them go.
const STOP_GRACE_MS: u64 = 300;
/// The bytes a file is sent in: one such chunk per connection is in memory at a time.
const FILE_CHUNK_BYTES: usize = 64 * 1024;
/// A connection's send buffer in the kernel (the kernel's own grows to megabytes): a socket is
/// writable again once a part of its buffer has drained, so a small one shows a client that
/// reads slowly as moving, where a large one would stay full for longer than the idle timeout.
/// Plenty for 127.0.0.1, where the round trip is microseconds.
const SEND_BUFFER_BYTES: usize = 64 * 1024;

/// What a server serves.
pub enum Files {
    /// The files under a folder (a canonical path) and a folder's `index.html` for the folder.
    Folder(PathBuf),
    /// The web viewer the program carries, at the paths Rerun's own server gives it.
    Viewer(Arc<WebViewerData>),
}

/// A running server; dropping it stops it, and closes every connection, within a second.
#[must_use = "dropping the server stops it"]
pub struct StaticServer {
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// The bounds every connection gets ([`IDLE_TIMEOUT_SECS`] and [`MAX_HEAD_BYTES`]; shorter in tests).
#[derive(Clone, Copy, Debug)]
struct Limits {
    idle_timeout: Duration,
    head_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { idle_timeout: Duration::from_secs(IDLE_TIMEOUT_SECS), head_bytes: MAX_HEAD_BYTES }
    }
}

/// The listener of a server on `port` of 127.0.0.1 (this machine only; a tunnel is the way in
/// from elsewhere). Bound before the server starts, so that a taken port is told at once.
pub fn bind(port: u16) -> io::Result<TcpListener> {
    TcpListener::bind((Ipv4Addr::LOCALHOST, port))
}

impl StaticServer {
    /// Serves `files` on `listener` from a thread named `name` until dropped.
    pub fn start(listener: TcpListener, files: Files, name: &str) -> io::Result<StaticServer> {
        StaticServer::start_with(listener, files, name, Limits::default())
    }

    fn start_with(
        listener: TcpListener,
        files: Files,
        name: &str,
        limits: Limits,
    ) -> io::Result<StaticServer> {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .thread_name(format!("{name}-files"))
            .build()?;
        listener.set_nonblocking(true)?;
        let listener = {
            let _inside = runtime.enter();
            tokio::net::TcpListener::from_std(listener)?
        };
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let files = Arc::new(files);
        let thread = std::thread::Builder::new().name(name.to_string()).spawn(move || {
            runtime.block_on(async move {
                tokio::select! {
                    () = accept_all(listener, files, limits) => {}
                    _ = stopped => {}
                }
            });
            // Drops every connection's task: a client that stalls cannot hold the stop up.
            runtime.shutdown_timeout(Duration::from_millis(STOP_GRACE_MS));
        })?;
        Ok(StaticServer { stop: Some(stop), thread: Some(thread) })
    }
}

impl Drop for StaticServer {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            // An error means the thread has ended already.
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Accepts connections for ever, each served by a task of its own.
async fn accept_all(listener: tokio::net::TcpListener, files: Arc<Files>, limits: Limits) {
    loop {
        match listener.accept().await {
            Ok((stream, _)) => {
                tokio::spawn(serve_connection(stream, files.clone(), limits));
            }
            // Out of file descriptors, say: wait for connections to close rather than spin.
            Err(_) => tokio::time::sleep(Duration::from_millis(100)).await,
        }
    }
}

/// One connection, until the client closes it, it breaks the protocol or it idles too long.
async fn serve_connection(stream: tokio::net::TcpStream, files: Arc<Files>, limits: Limits) {
    // Served without it, only more coarsely timed.
    let _ = socket2::SockRef::from(&stream).set_send_buffer_size(SEND_BUFFER_BYTES);
    let moved = Arc::new(LastMove::now());
    let io = TokioIo::new(Watched { stream, moved: moved.clone() });
    let service = hyper::service::service_fn(move |request| answer(files.clone(), request));
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        // A whole head within the idle timeout: a client that sends a byte now and then is idle too.
        .header_read_timeout(limits.idle_timeout)
        .max_buf_size(limits.head_bytes)
        // A body queued, not copied into the buffer (the viewer's wasm is 42 MB).
        .writev(true);
    let connection = builder.serve_connection(io, service);
    // An error is the client's (gone, too slow, malformed): nothing to tell the user.
    tokio::select! {
        _ = connection => {}
        () = until_idle(&moved, limits.idle_timeout) => {}
    }
}

/// When a connection last moved a byte, either way.
struct LastMove {
    start: Instant,
    millis: AtomicU64,
}

impl LastMove {
    fn now() -> LastMove {
        LastMove { start: Instant::now(), millis: AtomicU64::new(0) }
    }

    fn touch(&self) {
        let millis = u64::try_from(self.start.elapsed().as_millis()).unwrap_or(u64::MAX);
        self.millis.store(millis, Ordering::Relaxed);
    }

    fn idle(&self) -> Duration {
        self.start.elapsed().saturating_sub(Duration::from_millis(self.millis.load(Ordering::Relaxed)))
    }
}

/// Returns once the connection has moved nothing for `idle_timeout`.
async fn until_idle(moved: &LastMove, idle_timeout: Duration) {
    loop {
        let idle = moved.idle();
        if idle >= idle_timeout {
            return;
        }
        tokio::time::sleep(idle_timeout - idle).await;
    }
}

/// A connection's stream that notes each byte read or written, for [`until_idle`].
struct Watched {
    stream: tokio::net::TcpStream,
    moved: Arc<LastMove>,
}

impl AsyncRead for Watched {
    fn poll_read(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        let before = buf.filled().len();
        let poll = Pin::new(&mut this.stream).poll_read(cx, buf);
        if buf.filled().len() > before {
            this.moved.touch();
        }
        poll
    }
}

impl AsyncWrite for Watched {
    fn poll_write(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let poll = Pin::new(&mut this.stream).poll_write(cx, buf);
        noted(&this.moved, poll)
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let poll = Pin::new(&mut this.stream).poll_write_vectored(cx, bufs);
        noted(&this.moved, poll)
    }

    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().stream).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().stream).poll_shutdown(cx)
    }
}

/// `poll`, noted in `moved` if it wrote a byte.
fn noted(moved: &LastMove, poll: Poll<io::Result<usize>>) -> Poll<io::Result<usize>> {
    if matches!(poll, Poll::Ready(Ok(n)) if n > 0) {
        moved.touch();
    }
    poll
}

type Body = BoxBody<Bytes, io::Error>;

/// One request's answer: a refusal, the file it names, or 404.
async fn answer(files: Arc<Files>, request: Request<Incoming>) -> Result<Response<Body>, Infallible> {
    if let Some(refused) = refusal(&request) {
        return Ok(refused);
    }
    let head = request.method() == Method::HEAD;
    let path = request.uri().path().to_string();
    let response = match &*files {
        Files::Folder(root) => folder_file(root.clone(), path, head).await,
        Files::Viewer(data) => viewer_file(data, &path, head),
    };
    Ok(response.unwrap_or_else(|| text(StatusCode::NOT_FOUND, "not found")))
}

/// The answer to a request this server does not take: one whose Host is not this machine
/// (421), or whose method is not GET or HEAD (405).
fn refusal(request: &Request<Incoming>) -> Option<Response<Body>> {
    let mut hosts = request.headers().get_all(header::HOST).iter();
    let host = hosts.next().filter(|_| hosts.next().is_none()).and_then(|h| h.to_str().ok());
    let authority = request.uri().authority().map(|a| a.as_str());
    if !host.is_some_and(is_local) || !authority.is_none_or(is_local) {
        return Some(text(StatusCode::MISDIRECTED_REQUEST, "this server answers to localhost only"));
    }
    if !matches!(*request.method(), Method::GET | Method::HEAD) {
        let mut response = text(StatusCode::METHOD_NOT_ALLOWED, "only GET and HEAD are served");
        response.headers_mut().insert(header::ALLOW, HeaderValue::from_static("GET, HEAD"));
        return Some(response);
    }
    None
}

/// Whether a Host (`name` or `name:port`) names this machine.
fn is_local(host: &str) -> bool {
    let name_end = match host.strip_prefix('[') {
        Some(rest) => rest.find(']').map_or(host.len(), |i| i + 2),
        None => host.find(':').unwrap_or(host.len()),
    };
    let (name, port) = host.split_at(name_end);
    let port_ok = port.is_empty()
        || port.strip_prefix(':').is_some_and(|p| p.len() <= 5 && p.bytes().all(|b| b.is_ascii_digit()));
    port_ok && LOCAL_HOSTS.iter().any(|l| l.eq_ignore_ascii_case(name))
}

fn text(status: StatusCode, message: &'static str) -> Response<Body> {
    let mut response =
        Response::new(Full::new(Bytes::from_static(message.as_bytes())).map_err(never).boxed());
    *response.status_mut() = status;
    response
        .headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static("text/plain; charset=utf-8"));
    response
}

fn never(never: Infallible) -> io::Error {
    match never {}
}

/// A file's answer: its type and length, and its bytes unless the request is a HEAD.
fn file_response(kind: &'static str, len: u64, body: Option<Body>) -> Response<Body> {
    let mut response = Response::new(body.unwrap_or_else(|| Empty::new().map_err(never).boxed()));
    response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static(kind));
    response.headers_mut().insert(header::CONTENT_LENGTH, HeaderValue::from(len));
    response
}

/// The file `path` names under `root`, streamed; `None` when there is none.
async fn folder_file(root: PathBuf, path: String, head: bool) -> Option<Response<Body>> {
    let (file, len, kind) = tokio::task::spawn_blocking(move || open_under(&root, &path)).await.ok()??;
    let body = (!head).then(|| FileBody(tokio::fs::File::from_std(file)).boxed());
    Some(file_response(kind, len, body))
}

/// The file is checked once open: a regular file that really lies under `root`, so that a path
/// swapped for a link between `file_for`'s check and the open is not served.
fn open_under(root: &Path, path: &str) -> Option<(std::fs::File, u64, &'static str)> {
    let name = file_for(root, path)?;
    let (file, real) = crate::output::open_regular(&name).ok()?;
    if !real.starts_with(root) {
        return None;
    }
    let len = file.metadata().ok()?.len();
    Some((file, len, content_type(&name)))
}

/// A file's bytes as a response body, read a chunk at a time as the client takes them.
struct FileBody(tokio::fs::File);

impl hyper::body::Body for FileBody {
    type Data = Bytes;
    type Error = io::Error;

    fn poll_frame(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<io::Result<Frame<Bytes>>>> {
        let mut chunk = vec![0; FILE_CHUNK_BYTES];
        let mut buf = ReadBuf::new(&mut chunk);
        match Pin::new(&mut self.get_mut().0).poll_read(cx, &mut buf) {
            Poll::Pending => Poll::Pending,
            Poll::Ready(Err(e)) => Poll::Ready(Some(Err(e))),
            Poll::Ready(Ok(())) => {
                let read = buf.filled().len();
                chunk.truncate(read);
                Poll::Ready((read > 0).then(|| Ok(Frame::data(Bytes::from(chunk)))))
            }
        }
    }
}

/// One of the web viewer's files, as [`WebViewerData`] gives it.
type ViewerFile = fn(&WebViewerData) -> &[u8];

/// A part of the web viewer's files: the bytes of a response, without a copy.
struct ViewerPart {
    data: Arc<WebViewerData>,
    part: ViewerFile,
}

impl AsRef<[u8]> for ViewerPart {
    fn as_ref(&self) -> &[u8] {
        (self.part)(&self.data)
    }
}

/// The web viewer's files by path, as Rerun's server serves them (`/?url=...` opens a stream).
const VIEWER_FILES: [(&str, &str, ViewerFile); 9] = [
    ("/", "text/html; charset=utf-8", WebViewerData::index_html),
    ("/index.html", "text/html; charset=utf-8", WebViewerData::index_html),
    ("/favicon.ico", "image/x-icon", WebViewerData::favicon),
    ("/apple-touch-icon.png", "image/png", WebViewerData::apple_touch_icon),
    ("/sw.js", "text/javascript", WebViewerData::sw_js),
    ("/re_viewer.js", "text/javascript", WebViewerData::viewer_js),
    ("/re_viewer_bg.wasm", "application/wasm", WebViewerData::viewer_wasm),
    ("/signed-in", "text/html; charset=utf-8", WebViewerData::signed_in_html),
    ("/signed-out", "text/html; charset=utf-8", WebViewerData::signed_out_html),
];

fn viewer_file(data: &Arc<WebViewerData>, path: &str, head: bool) -> Option<Response<Body>> {
    let (_, kind, part) = VIEWER_FILES.iter().find(|(p, _, _)| *p == path)?;
    let bytes = Bytes::from_owner(ViewerPart { data: data.clone(), part: *part });
    let len = bytes.len() as u64;
    let body = (!head).then(|| Full::new(bytes).map_err(never).boxed());
    Some(file_response(kind, len, body))
}

/// The file a URL names under `root`: its path without query, percent-decoded, with no `..`
/// and no link that leads out of `root`.
fn file_for(root: &Path, url: &str) -> Option<PathBuf> {
    let path = url.split(['?', '#']).next().unwrap_or("");
    let decoded = percent_decode(path)?;
    let relative = Path::new(decoded.trim_start_matches('/'));
    if !relative.components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir)) {
        return None;
    }
    let mut full = root.join(relative);
    if full.is_dir() {
        full = full.join("index.html");
    }
    let real = full.canonicalize().ok()?;
    (real.starts_with(root) && real.is_file()).then_some(real)
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" => "text/javascript",
        "wasm" => "application/wasm",
        "css" => "text/css",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        "ico" => "image/x-icon",
        "json" => "application/json",
        "md" | "csv" | "toml" => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use std::io::{Read, Write};
    use std::net::TcpStream;
    use std::path::PathBuf;
    use std::time::Duration;

    use super::{Files, Limits, StaticServer, bind, file_for, is_local};

    fn temp_root(name: &str) -> PathBuf {
        let root = std::env::temp_dir().join(format!("neurogen-{name}-{}", std::process::id()));
        std::fs::create_dir_all(root.join("viewer")).unwrap();
        root.canonicalize().unwrap()
    }

    /// Files under the root are served; `..`, encoded or not, and missing files are not.
    #[test]
    fn only_files_under_the_root_are_served() {
        let root = temp_root("serve-test");
        std::fs::write(root.join("index.html"), "x").unwrap();
        std::fs::write(root.join("viewer/index.html"), "y").unwrap();
        assert_eq!(file_for(&root, "/"), Some(root.join("index.html")));
        assert_eq!(file_for(&root, "/viewer/?url=x"), Some(root.join("viewer/index.html")));
        assert_eq!(file_for(&root, "/viewer%2Findex.html"), Some(root.join("viewer/index.html")));
        for bad in ["/../etc/passwd", "/%2e%2e/etc/passwd", "/viewer/../../x", "/missing.html", "/%zz"] {
            assert_eq!(file_for(&root, bad), None, "{bad}");
        }
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// This machine's names with any port are served; any other name, or a name with more, is not.
    #[test]
    fn a_host_is_this_machine_or_refused() {
        for good in ["localhost", "LocalHost:9090", "127.0.0.1:8000", "[::1]", "[::1]:8000", "localhost:"] {
            assert!(is_local(good), "{good}");
        }
        let bad = ["evil.example", "evil.example:8000", "localhost.evil.example", "127.0.0.1.nip.io:80"];
        for bad in bad.into_iter().chain([
            "localhost:80:80",
            "localhost:x",
            "[::1",
            "[::2]:80",
            "",
            "user@localhost",
        ]) {
            assert!(!is_local(bad), "{bad}");
        }
    }

    /// What a client reads of its connection: `Some(bytes)` once the server closes it, `None`
    /// if it is still open after the socket's read timeout. Reads `at_most` bytes, if given.
    fn read_until_closed(stream: &mut TcpStream, at_most: Option<usize>) -> Option<usize> {
        let mut buf = vec![0; 256 * 1024];
        let mut got = 0;
        while at_most.is_none_or(|n| got < n) {
            let want = at_most.map_or(buf.len(), |n| (n - got).min(buf.len()));
            match stream.read(&mut buf[..want]) {
                Ok(0) => return Some(got),
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => return Some(got),
                Err(_) => return None,
            }
        }
        Some(got)
    }

    /// With a 1 s idle timeout: a client that sent half a request, and one that stopped reading a
    /// download, are closed; one that reads slowly but steadily gets its file whole, though it
    /// takes longer than the timeout.
    #[test]
    fn a_connection_that_moves_nothing_is_closed_and_a_slow_one_is_not() {
        let root = temp_root("serve-idle");
        let size = 32 << 20;
        std::fs::write(root.join("big.bin"), vec![7u8; size]).unwrap();
        let listener = bind(0).unwrap();
        let port = listener.local_addr().unwrap().port();
        let limits = Limits { idle_timeout: Duration::from_secs(1), ..Limits::default() };
        let _server =
            StaticServer::start_with(listener, Files::Folder(root.clone()), "test-http", limits).unwrap();
        let connect = || {
            let s = TcpStream::connect(("127.0.0.1", port)).unwrap();
            s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            s
        };
        let get = b"GET /big.bin HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
        let mut half = connect();
        half.write_all(b"GET /big.bin HTTP/1.1\r\nHost: loc").unwrap();
        let (mut stalled, mut slow) = (connect(), connect());
        stalled.write_all(get).unwrap();
        slow.write_all(get).unwrap();
        let step = 256 * 1024;
        for _ in 0..10 {
            assert_eq!(read_until_closed(&mut slow, Some(step)), Some(step), "the slow reader was cut off");
            std::thread::sleep(Duration::from_millis(300));
        }
        let rest = read_until_closed(&mut slow, None).unwrap_or(0);
        assert!(10 * step + rest > size, "the slow reader was cut off after {} bytes", 10 * step + rest);
        assert!(read_until_closed(&mut half, None).is_some(), "a half request was kept open");
        let sent = read_until_closed(&mut stalled, None);
        assert!(sent.is_some_and(|n| n < size), "a client that stopped reading was kept open: {sent:?}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
