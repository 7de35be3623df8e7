//! Which cores this process may run on, and pinning a thread to one of them.

/// The CPUs this process may run on (its affinity mask, which `taskset` and cpusets narrow), in
/// order; empty where the system does not say.
pub fn allowed_cpus() -> Vec<usize> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: a zeroed cpu_set_t is a valid empty set, filled in by the kernel for this
        // process; CPU_ISSET only reads it within its size.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
                return Vec::new();
            }
            (0..libc::CPU_SETSIZE as usize).filter(|&cpu| libc::CPU_ISSET(cpu, &set)).collect()
        }
    }
    #[cfg(not(target_os = "linux"))]
    Vec::new()
}

/// Keeps the calling thread on `cpu`. Best effort: where it fails, the thread runs where the
/// kernel puts it, which changes its speed, never its results.
pub fn pin_current_thread(cpu: usize) {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: a zeroed cpu_set_t is a valid empty set; the call touches only it and this thread.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu, &mut set);
            let _ = libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = cpu;
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::allowed_cpus;

    /// A pool with a thread per allowed core has each thread on a core of its own; a smaller pool
    /// is left free to run anywhere.
    #[test]
    fn a_pool_for_every_core_pins_one_thread_to_each() {
        let cpus = allowed_cpus();
        assert!(!cpus.is_empty(), "the process runs on some CPU");
        let masks = |pool: rayon::ThreadPool| {
            let mut masks = pool.broadcast(|ctx| (ctx.index(), allowed_cpus()));
            masks.sort();
            masks.into_iter().map(|(_, mask)| mask).collect::<Vec<_>>()
        };
        let full = masks(crate::app::thread_pool(cpus.len()).unwrap());
        if cpus.len() > 1 {
            let expected: Vec<Vec<usize>> = cpus.iter().map(|&cpu| vec![cpu]).collect();
            assert_eq!(full, expected);
        } else {
            assert_eq!(full, vec![cpus.clone()]);
        }
        assert_eq!(masks(crate::app::thread_pool(1).unwrap()), vec![cpus]);
    }
}
