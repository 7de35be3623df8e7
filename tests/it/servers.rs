//! `serve` and `--serve-web`'s viewer against clients that misbehave: one that stalls mid-request
//! or stops reading mid-download delays no other, and Ctrl-C or SIGTERM still stops the program
//! at once; a method other than GET and HEAD, a Host that is not this machine, a head too large
//! and an HTTP/2 request line are each refused at once. (The idle timeout, 30 s, is tested in
//! `src/log/http.rs` with a shorter one.)

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::common::{neurogen, temp_dir};
use crate::web::free_port;

/// The size of `big.bin` in a served folder: more than the sockets of a connection buffer.
const BIG_BYTES: usize = 32 << 20;
/// How long a client waits for an answer (or a close) before the server is said to hang.
const ANSWER_SECS: u64 = 2;

/// A program under test that serves on `port`; killed if the test ends first.
struct Server {
    child: Child,
    port: u16,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `neurogen serve` of a folder with an `index.html` and a `big.bin`, once it listens.
fn serve(name: &str) -> Server {
    let dir = temp_dir(name);
    std::fs::write(dir.join("index.html"), "<p>page</p>").unwrap();
    std::fs::write(dir.join("big.bin"), vec![1u8; BIG_BYTES]).unwrap();
    let port = free_port();
    let child = neurogen().arg("serve").arg(&dir).args(["--port", &port.to_string()]).spawn().unwrap();
    let server = Server { child, port };
    for _ in 0..100 {
        if TcpStream::connect(("127.0.0.1", port)).is_ok() {
            return server;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("nothing listens on {port}");
}

/// A short `evolve --serve-web`, once its run is done and it only serves the viewer (on `port`).
fn serve_web(name: &str) -> Server {
    let dir = temp_dir(name);
    let (web, grpc) = (free_port(), free_port());
    let mut child = neurogen()
        .args(["evolve", "--generations", "2", "--population", "10", "--serve-web"])
        .args(["--web-port", &web.to_string(), "--grpc-port", &grpc.to_string(), "--out"])
        .arg(dir.join("run"))
        .arg("--save")
        .arg(dir.join("run.rrd"))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (said, lines) = mpsc::channel();
    let stderr = BufReader::new(child.stderr.take().unwrap());
    // Read to the end: a program whose stderr is closed fails when it says it stopped.
    std::thread::spawn(move || stderr.lines().map_while(Result::ok).for_each(|l| drop(said.send(l))));
    let server = Server { child, port: web };
    let mut seen = Vec::new();
    while let Ok(line) = lines.recv_timeout(Duration::from_secs(120)) {
        if line.contains("still serving") {
            return server;
        }
        seen.push(line);
    }
    panic!("evolve --serve-web did not say it was still serving:\n{}", seen.join("\n"));
}

/// A connection to `port`, its reads and writes given up after `ANSWER_SECS`.
fn connect(port: u16) -> TcpStream {
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(ANSWER_SECS))).unwrap();
    stream.set_write_timeout(Some(Duration::from_secs(ANSWER_SECS))).unwrap();
    stream
}

/// `request` sent (as far as the server takes it), and all the server answers until it closes
/// the connection: empty if it closes or resets it without an answer. Fails if the server has
/// neither answered nor closed within `ANSWER_SECS`.
fn exchange(port: u16, request: &[u8]) -> String {
    let mut stream = connect(port);
    // A server that refuses a request may close before it is all sent.
    let _ = stream.write_all(request);
    let mut answer = Vec::new();
    let mut buf = [0u8; 64 * 1024];
    loop {
        match stream.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => answer.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => break,
            Err(e) => panic!("no answer and no close within {ANSWER_SECS} s ({e}); so far: {answer:?}"),
        }
    }
    String::from_utf8_lossy(&answer).into_owned()
}

/// A request of one connection, with a Host.
fn request(method: &str, path: &str, host: &str) -> Vec<u8> {
    format!("{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n").into_bytes()
}

/// An answer's status code, if it has one.
fn status(answer: &str) -> Option<u16> {
    let rest = answer.strip_prefix("HTTP/1.1 ").or_else(|| answer.strip_prefix("HTTP/1.0 "))?;
    rest.get(..3)?.parse().ok()
}

/// Two clients that hold a connection each: one sent half a request, the other asked for
/// `path` (larger than the sockets buffer) and reads nothing.
fn stall(port: u16, path: &str) -> [TcpStream; 2] {
    let mut half = connect(port);
    half.write_all(b"GET / HTTP/1.1\r\nHost: localhost\r\nAccept: */").unwrap();
    let mut stuck = connect(port);
    stuck.write_all(format!("GET {path} HTTP/1.1\r\nHost: localhost\r\n\r\n").as_bytes()).unwrap();
    // The server has begun to send before anyone else asks.
    std::thread::sleep(Duration::from_millis(500));
    [half, stuck]
}

/// SIGTERM to the program; its exit, if it comes within 3 s.
fn terminate(server: &mut Server) -> Option<ExitStatus> {
    let pid = server.child.id().to_string();
    assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    let asked = Instant::now();
    while asked.elapsed() < Duration::from_secs(3) {
        if let Some(exit) = server.child.try_wait().unwrap() {
            return Some(exit);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}

/// A client that stalls mid-request and one that stopped reading a download delay no other
/// client, and SIGTERM stops the server at once, though both still hold their connections.
#[test]
fn serve_answers_others_while_clients_stall_and_stops_when_told() {
    let mut server = serve("servers-stall");
    let _stalled = stall(server.port, "/big.bin");
    let answer = exchange(server.port, &request("GET", "/", "localhost"));
    assert_eq!(status(&answer), Some(200), "{answer}");
    assert!(answer.ends_with("<p>page</p>"), "{answer}");
    let exit = terminate(&mut server);
    assert!(exit.is_some_and(|e| e.success()), "serve did not stop within 3 s of SIGTERM: {exit:?}");
}

/// GET and HEAD are served (HEAD without the body); any other method is answered 405 with the
/// methods that are.
#[test]
fn serve_answers_get_and_head_only() {
    let server = serve("servers-methods");
    for method in ["POST", "PUT", "DELETE", "PATCH", "OPTIONS"] {
        let answer = exchange(server.port, &request(method, "/", "localhost"));
        assert_eq!(status(&answer), Some(405), "{method}: {answer}");
        assert!(answer.to_lowercase().contains("\r\nallow: get, head\r\n"), "{method}: {answer}");
    }
    let head = exchange(server.port, &request("HEAD", "/big.bin", "localhost"));
    assert_eq!(status(&head), Some(200), "{head}");
    assert!(head.contains(&format!("content-length: {BIG_BYTES}\r\n")), "{head}");
    assert!(head.ends_with("\r\n\r\n"), "a body after the head of a HEAD: {} bytes", head.len());
}

/// A request whose Host is not this machine (a page elsewhere that rebound its name to
/// 127.0.0.1) is refused; this machine's names, with any port, are served.
#[test]
fn serve_refuses_a_host_that_is_not_this_machine() {
    let server = serve("servers-host");
    let port = server.port;
    for host in ["evil.example".to_string(), format!("evil.example:{port}"), "localhost.evil.example".into()]
    {
        let answer = exchange(port, &request("GET", "/", &host));
        assert!(matches!(status(&answer), Some(421 | 403)), "{host}: {answer}");
    }
    let without = exchange(port, b"GET / HTTP/1.0\r\n\r\n");
    assert!(matches!(status(&without), Some(421 | 403 | 400)), "no Host: {without}");
    for host in [format!("localhost:{port}"), format!("127.0.0.1:{port}"), format!("[::1]:{port}")] {
        assert_eq!(status(&exchange(port, &request("GET", "/", &host))), Some(200), "{host}");
    }
}

/// A header line of 1 MiB is refused (431, or the connection closed) at once, and the server
/// goes on answering others.
#[test]
fn serve_refuses_a_huge_header_and_goes_on() {
    let server = serve("servers-header");
    let mut huge = b"GET / HTTP/1.1\r\nHost: localhost\r\nX-Big: ".to_vec();
    huge.extend(std::iter::repeat_n(b'a', 1 << 20));
    huge.extend(b"\r\n\r\n");
    let answer = exchange(server.port, &huge);
    assert!(matches!(status(&answer), None | Some(431 | 400)), "{answer}");
    assert!(answer.is_empty() || status(&answer).is_some(), "{answer}");
    assert_eq!(status(&exchange(server.port, &request("GET", "/", "localhost"))), Some(200));
}

/// An HTTP/2 request line (and HTTP/2's preface) is answered or closed at once, not left hanging.
#[test]
fn serve_answers_or_closes_an_http2_request_at_once() {
    let server = serve("servers-http2");
    for request in [&b"GET / HTTP/2.0\r\nHost: localhost\r\n\r\n"[..], b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n"] {
        let answer = exchange(server.port, request);
        assert_ne!(status(&answer), Some(200), "{answer}");
    }
}

/// The viewer `--serve-web` serves, after its run: the same refusals as `serve`, its files with
/// their types (the wasm as application/wasm), the page with its `?url=`.
#[test]
fn serve_web_viewer_refuses_what_serve_refuses() {
    let server = serve_web("servers-web-refusals");
    let port = server.port;
    let evil = exchange(port, &request("GET", "/", "evil.example"));
    assert!(matches!(status(&evil), Some(421 | 403)), "{evil}");
    let post = exchange(port, &request("POST", "/", "localhost"));
    assert_eq!(status(&post), Some(405), "{post}");
    assert!(post.to_lowercase().contains("\r\nallow: get, head\r\n"), "{post}");
    let wasm = exchange(port, &request("HEAD", "/re_viewer_bg.wasm", &format!("localhost:{port}")));
    assert_eq!(status(&wasm), Some(200), "{wasm}");
    assert!(wasm.contains("content-type: application/wasm\r\n") && wasm.ends_with("\r\n\r\n"), "{wasm}");
    let page =
        exchange(port, &request("GET", "/?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A1%2Fproxy", "localhost"));
    assert!(status(&page) == Some(200) && page.contains("text/html"), "{page}");
    for path in ["/re_viewer.js", "/favicon.ico", "/index.html"] {
        assert_eq!(status(&exchange(port, &request("HEAD", path, "localhost"))), Some(200), "{path}");
    }
    assert_eq!(status(&exchange(port, &request("GET", "/missing", "localhost"))), Some(404));
}

/// A client that stalls mid-request and one that stopped reading the viewer's wasm delay no
/// other, and SIGTERM stops the program at once after its run, though both still hold on.
#[test]
fn serve_web_viewer_answers_others_while_clients_stall_and_stops_when_told() {
    let mut server = serve_web("servers-web-stall");
    let _stalled = stall(server.port, "/re_viewer_bg.wasm");
    let answer = exchange(server.port, &request("GET", "/re_viewer.js", "localhost"));
    assert_eq!(status(&answer), Some(200), "{}", answer.get(..200).unwrap_or(&answer));
    let exit = terminate(&mut server);
    assert!(exit.is_some(), "evolve --serve-web did not stop within 3 s of SIGTERM");
}
