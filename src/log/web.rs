//! `--serve-web`: a run watched in a browser. The SDK's own gRPC server holds the stream (a
//! browser that joins late is sent everything so far, oldest first, up to the server's memory
//! limit) and our static server ([`super::http`]) serves the viewer, the SDK's version, built into
//! the program. Both listen on localhost only: a browser elsewhere reaches them through an SSH tunnel.

use std::net::{Ipv4Addr, TcpListener};
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;
use re_web_viewer_server::WebViewerData;
use rerun::grpc_server::GrpcServerSink;
use rerun::log::{ChunkBatcherConfig, LogMsg};
use rerun::sink::{LogSink, SinkFlushError};

use super::http::{self, Files, StaticServer};
use crate::error::InputError;

/// The address both servers listen on.
const BIND_IP: &str = "127.0.0.1";
/// The web viewer's port without `--web-port`: Rerun's own default.
pub const DEFAULT_WEB_PORT: u16 = re_web_viewer_server::DEFAULT_WEB_VIEWER_SERVER_PORT;
/// The stream's port without `--grpc-port`: Rerun's own default.
pub const DEFAULT_GRPC_PORT: u16 = rerun::DEFAULT_SERVER_PORT;

/// The two servers of `--serve-web`, shared by every recording of the process (a reproduction's
/// experiments are recordings of their own on one server). They stop when the last handle goes.
#[derive(Clone)]
pub struct WebServe(Arc<Servers>);

struct Servers {
    grpc: Arc<GrpcServerSink>,
    _viewer: StaticServer,
    url: String,
}

impl WebServe {
    /// Starts both servers, each port checked free first so that a taken one is named (an
    /// [`InputError`]; a server that cannot start for another reason is an error of its own).
    pub fn start(web_port: u16, grpc_port: u16) -> anyhow::Result<WebServe> {
        if web_port == grpc_port {
            return Err(port_error("--grpc-port", grpc_port, "a port other than --web-port's").into());
        }
        check_free("--grpc-port", grpc_port)?;
        let listener =
            http::bind(web_port).map_err(|e| port_error("--web-port", web_port, &e.to_string()))?;
        let data = WebViewerData::load(None).context("the web viewer the program carries")?;
        let grpc = GrpcServerSink::new(BIND_IP, grpc_port, rerun::ServerOptions::default())
            .map_err(|e| port_error("--grpc-port", grpc_port, &e.to_string()))?;
        let viewer = StaticServer::start(listener, Files::Viewer(Arc::new(data)), "viewer-http")
            .context("starting the web viewer's server")?;
        // The dark theme the recordings' colours are chosen for, whatever the browser's own.
        let url = format!(
            "http://localhost:{web_port}/?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A{grpc_port}%2Fproxy&persist=0&theme=dark"
        );
        Ok(WebServe(Arc::new(Servers { grpc: Arc::new(grpc), _viewer: viewer, url })))
    }

    /// The page a browser opens to watch.
    pub fn viewer_url(&self) -> &str {
        &self.0.url
    }

    /// A sink for one recording: its messages go to the shared server.
    pub(super) fn sink(&self) -> ServedSink {
        ServedSink(self.0.grpc.clone())
    }
}

impl std::fmt::Debug for WebServe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("WebServe").field(&self.0.url).finish()
    }
}

impl PartialEq for WebServe {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

fn port_error(flag: &str, port: u16, why: &str) -> InputError {
    InputError::flag(flag, format!("a free port on {BIND_IP} ({port}: {why}); choose another with {flag} N"))
}

fn check_free(flag: &str, port: u16) -> Result<(), InputError> {
    TcpListener::bind((Ipv4Addr::LOCALHOST, port))
        .map(drop)
        .map_err(|e| port_error(flag, port, &e.to_string()))
}

/// One recording's way into the shared gRPC server.
pub(super) struct ServedSink(Arc<GrpcServerSink>);

impl LogSink for ServedSink {
    fn send(&self, msg: LogMsg) {
        self.0.send(msg);
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        self.0.flush_blocking(timeout)
    }

    fn default_batcher_config(&self) -> ChunkBatcherConfig {
        self.0.default_batcher_config()
    }
}
