//! neurogen's Python module (`neurogen._neurogen`): the library behind the command line, reached
//! from Python. The simulator, the settings and their checks, the run folder and the recordings
//! are the library's own; this crate only turns Python values into them and back, and releases
//! the GIL while the simulator runs.

use pyo3::prelude::*;

mod arrays;
mod errors;
mod evolve;
mod settings;
mod task;
mod vector;

/// neurogen's native module; `import neurogen` is the package to use.
#[pymodule]
fn _neurogen(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<errors::InputError>())?;
    m.add_class::<task::Task>()?;
    m.add_class::<task::Evaluation>()?;
    m.add_class::<vector::VectorCore>()?;
    m.add_class::<evolve::Run>()?;
    m.add_class::<evolve::Generation>()?;
    m.add_function(wrap_pyfunction!(evolve::evolve, m)?)?;
    m.add("KILL_CAUSES", task::kill_cause_names())?;
    m.add_function(wrap_pyfunction!(run_program, m)?)?;
    Ok(())
}

/// Runs the `neurogen` program on `argv` (the program's name first), the GIL released, and
/// returns its exit status: the `neurogen` command that `pip install` puts on the PATH.
#[pyfunction]
fn run_program(py: Python<'_>, argv: Vec<std::ffi::OsString>) -> u8 {
    py.detach(|| neurogen::run_program(argv))
}
