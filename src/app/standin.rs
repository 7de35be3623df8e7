//! `neurogen viewer-standin` (hidden): a gRPC server on 127.0.0.1 that takes a recording like a
//! viewer would, so tests can make a viewer disappear mid-run by killing it.

use crate::app::Exit;

pub fn run(port: u16) -> anyhow::Result<Exit> {
    let options = rerun::ServerOptions {
        memory_limit: rerun::MemoryLimit::from_bytes(64 * 1024 * 1024),
        ..Default::default()
    };
    let _server = rerun::RecordingStreamBuilder::new("neurogen-viewer-standin").serve_grpc_opts(
        "127.0.0.1",
        port,
        options,
    )?;
    println!("listening on rerun+http://127.0.0.1:{port}/proxy");
    loop {
        std::thread::park();
    }
}
