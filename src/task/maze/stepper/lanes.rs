//! Many episodes of a maze task at once, one in each of [`LANES`] vector lanes: the sensing
//! ([`Walls::sense_lanes`]) and the policy run lane-wide, the move and the reward lane by lane
//! through the single episode's own step ([`MazeTask::step_going`]). A lane whose episode ends,
//! or is stuck for good and carried on to its end, takes the next job; when the jobs run out and
//! only a few lanes are left, those finish one at a time. Every lane does the single episode's
//! IEEE operations in its order, so every life is [`MazeTask::live_from`]'s bit for bit,
//! whichever lanes, path or batch it was lived in.

#![allow(clippy::needless_range_loop, reason = "a loop over the lanes indexes each lane's values alike")]

use super::super::walls::{LANES, LanePoses, LaneSenses, Lanes};
use super::{Going, MazeLife, MazeTask, Reward, Wheels};
use crate::brain::Genome;
use crate::sim::Pose;
use crate::spec::maze_genome_len;

/// Fewer jobs than this are lived one at a time: lanes left empty cost more than they give.
const FEWEST_JOBS: usize = 4;
/// When no job is left to start, this many lanes or fewer finish one at a time.
const LAST_LANES: usize = 2;

/// The instructions a batch runs its lanes with, chosen at run time for the CPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VectorPath {
    /// x86-64-v4: 512-bit AVX-512 registers.
    Avx512,
    /// x86-64-v3: 256-bit AVX2 registers.
    Avx2,
    /// Whatever the build targets (SSE2 on any x86-64).
    Portable,
}

impl VectorPath {
    /// Every path, the widest first.
    pub const ALL: [VectorPath; 3] = [VectorPath::Avx512, VectorPath::Avx2, VectorPath::Portable];

    /// The widest path this CPU runs.
    pub fn best() -> VectorPath {
        VectorPath::ALL.into_iter().find(|p| p.available()).unwrap_or(VectorPath::Portable)
    }

    /// Whether this CPU runs it.
    pub fn available(self) -> bool {
        match self {
            VectorPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            VectorPath::Avx2 => crate::sim::x86_64_v3(),
            #[cfg(target_arch = "x86_64")]
            VectorPath::Avx512 => {
                use std::arch::is_x86_feature_detected as has;
                crate::sim::x86_64_v3()
                    && has!("avx512f")
                    && has!("avx512bw")
                    && has!("avx512dq")
                    && has!("avx512vl")
                    && has!("avx512cd")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Its name, as `bench` prints it.
    pub fn name(self) -> &'static str {
        match self {
            VectorPath::Avx512 => "AVX-512",
            VectorPath::Avx2 => "AVX2",
            VectorPath::Portable => "portable",
        }
    }
}

impl MazeTask {
    /// The episode of each job (a genome and its start), scored by `reward`, none recorded: each
    /// [`MazeTask::live_from`]'s, lived many at once in the widest vector lanes this CPU has.
    pub fn live_many<R: Reward + ?Sized>(&self, jobs: &[(&Genome, Pose)], reward: &R) -> Vec<MazeLife> {
        self.live_many_on(VectorPath::best(), jobs, reward)
    }

    /// [`MazeTask::live_many`] on `path` (the portable one when this CPU lacks it).
    pub fn live_many_on<R: Reward + ?Sized>(
        &self,
        path: VectorPath,
        jobs: &[(&Genome, Pose)],
        reward: &R,
    ) -> Vec<MazeLife> {
        if jobs.len() < FEWEST_JOBS || self.lane_senses().is_none() {
            return jobs
                .iter()
                .map(|&(genome, start)| self.live_from(genome, start, reward, false))
                .collect();
        }
        match path {
            // SAFETY: each path is taken only when the CPU was found at run time to have every
            // feature its copy is compiled with.
            #[cfg(target_arch = "x86_64")]
            VectorPath::Avx512 if path.available() => unsafe { self.lanes_avx512(jobs, reward) },
            #[cfg(target_arch = "x86_64")]
            VectorPath::Avx2 if path.available() => unsafe { self.lanes_avx2(jobs, reward) },
            _ => self.lanes(jobs, reward),
        }
    }

    /// [`MazeTask::lanes`] compiled for x86-64-v4 CPUs (AVX-512, not FMA: the same IEEE
    /// operations, so the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(
        enable = "sse3,ssse3,sse4.1,sse4.2,popcnt,avx,avx2,bmi1,bmi2,lzcnt,movbe,avx512f,avx512bw,avx512dq,avx512vl,avx512cd"
    )]
    fn lanes_avx512<R: Reward + ?Sized>(&self, jobs: &[(&Genome, Pose)], reward: &R) -> Vec<MazeLife> {
        self.lanes(jobs, reward)
    }

    /// [`MazeTask::lanes`] compiled for x86-64-v3 CPUs (AVX2, not FMA).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "sse3,ssse3,sse4.1,sse4.2,popcnt,avx,avx2,bmi1,bmi2,lzcnt,movbe")]
    fn lanes_avx2<R: Reward + ?Sized>(&self, jobs: &[(&Genome, Pose)], reward: &R) -> Vec<MazeLife> {
        self.lanes(jobs, reward)
    }

    /// The sensing of the lanes, when they give the single episode's results in this maze.
    fn lane_senses(&self) -> Option<LaneSenses> {
        LaneSenses::new(&self.walls, self.laser_angles_rad.len(), self.laser_range_mm, self.radius_mm)
    }

    /// The jobs flowing through the lanes, compiled into each of its callers.
    #[inline(always)]
    fn lanes<R: Reward + ?Sized>(&self, jobs: &[(&Genome, Pose)], reward: &R) -> Vec<MazeLife> {
        let Some(senses) = self.lane_senses() else {
            return jobs
                .iter()
                .map(|&(genome, start)| self.live_from(genome, start, reward, false))
                .collect();
        };
        let mut lives: Vec<Option<MazeLife>> = vec![None; jobs.len()];
        let mut batch = Batch::new(self, senses);
        let mut queue = jobs.iter().enumerate();
        for l in 0..LANES {
            batch.take(self, l, queue.next());
        }
        loop {
            let active = batch.lanes.iter().filter(|lane| lane.is_some()).count();
            if active == 0 {
                break;
            }
            if active <= LAST_LANES && queue.len() == 0 {
                batch.finish_alone(self, jobs, reward, &mut lives);
                break;
            }
            let actions = batch.decide(self);
            for (l, actions) in actions.into_iter().enumerate() {
                let Some((job, going)) = &mut batch.lanes[l] else { continue };
                self.step_going(going, &actions, reward, batch.senses.sensed[l], None);
                if going.run.ended {
                    let job = *job;
                    if let Some((_, going)) = batch.lanes[l].take() {
                        lives[job] = Some(going.finished());
                    }
                    batch.take(self, l, queue.next());
                }
            }
        }
        // Every job was taken into a lane and its life written when it ended; were one missed, it
        // would be lived here, alone, to the same result.
        let alone = |&(genome, start): &(&Genome, Pose)| self.live_from(genome, start, reward, false);
        lives.into_iter().zip(jobs).map(|(life, job)| life.unwrap_or_else(|| alone(job))).collect()
    }
}

/// The lanes and their scratch: each lane's job and episode, its policy's genes, what it sensed.
struct Batch {
    lanes: [Option<(usize, Going)>; LANES],
    poses: LanePoses,
    policy: LaneMlp,
    senses: LaneSenses,
    observation: Vec<Lanes>,
}

impl Batch {
    fn new(task: &MazeTask, senses: LaneSenses) -> Batch {
        Batch {
            lanes: Default::default(),
            poses: LanePoses::default(),
            policy: LaneMlp::new(task.inputs(), task.hidden),
            senses,
            observation: vec![[0.0; LANES]; task.inputs()],
        }
    }

    /// Lane `l` given `job` (its index, genome and start), or left empty.
    fn take(&mut self, task: &MazeTask, l: usize, job: Option<(usize, &(&Genome, Pose))>) {
        let Some((index, &(genome, start))) = job else { return };
        self.policy.load(l, genome);
        self.lanes[l] = Some((index, task.going(start)));
    }

    /// Every lane senses at its pose and its policy decides: each lane's wheels, of its actions
    /// as the single episode clamps them (an empty lane's are not used).
    #[inline(always)]
    fn decide(&mut self, task: &MazeTask) -> [Wheels; LANES] {
        for (l, lane) in self.lanes.iter().enumerate() {
            if let Some((_, going)) = lane {
                self.poses.set(l, going.run.pose);
            }
        }
        let angles = &task.laser_angles_rad;
        task.walls.sense_lanes(&self.poses, angles, &mut self.senses);
        let n_lasers = angles.len();
        for (o, hits) in self.observation.iter_mut().zip(&self.senses.nearest) {
            for l in 0..LANES {
                o[l] = if hits[l].is_finite() { hits[l] / task.unit_mm } else { task.laser_no_hit };
            }
        }
        for (l, lane) in self.lanes.iter().enumerate() {
            if let Some((_, going)) = lane {
                self.observation[n_lasers][l] = going.run.bumpers[0];
                self.observation[n_lasers + 1][l] = going.run.bumpers[1];
            }
        }
        let [left, right] = self.policy.act(&self.observation);
        std::array::from_fn(|l| task.wheels([left[l].clamp(-1.0, 1.0), right[l].clamp(-1.0, 1.0)]))
    }

    /// The lanes still going, each finished alone by the single episode's loop.
    fn finish_alone<R: Reward + ?Sized>(
        &mut self,
        task: &MazeTask,
        jobs: &[(&Genome, Pose)],
        reward: &R,
        lives: &mut [Option<MazeLife>],
    ) {
        for lane in &mut self.lanes {
            if let Some((job, mut going)) = lane.take() {
                let mut policy = task.policy(jobs[job].0);
                task.go_on(&mut policy, &mut going, reward, false);
                lives[job] = Some(going.finished());
            }
        }
    }
}

/// Each lane's MLP ([`super::Mlp`] a lane): the genes gene-major, each gene's value in every lane.
struct LaneMlp {
    inputs: usize,
    genes: Vec<Lanes>,
    hidden: Vec<Lanes>,
}

impl LaneMlp {
    fn new(inputs: usize, hidden: usize) -> LaneMlp {
        LaneMlp {
            inputs,
            genes: vec![[0.0; LANES]; maze_genome_len(inputs, hidden)],
            hidden: vec![[0.0; LANES]; hidden],
        }
    }

    /// Lane `l` given the policy of `genome` (genes missing read 0, as the single policy's).
    fn load(&mut self, l: usize, genome: &Genome) {
        for (k, gene) in self.genes.iter_mut().enumerate() {
            gene[l] = genome.0.get(k).copied().unwrap_or(0.0);
        }
    }

    /// Each lane's two actions for its observation (`o[i][l]`, input i of lane l), each sum in
    /// the single policy's order.
    #[inline(always)]
    fn act(&mut self, o: &[Lanes]) -> [Lanes; 2] {
        let (n, h) = (self.inputs, self.hidden.len());
        let (first, second) = self.genes.split_at((n + 1) * h);
        let (weights, biases) = first.split_at(n * h);
        for (j, unit) in self.hidden.iter_mut().enumerate() {
            let mut sum = biases[j];
            for (i, x) in o[..n].iter().enumerate() {
                let w = &weights[i * h + j];
                for l in 0..LANES {
                    sum[l] += x[l] * w[l];
                }
            }
            for l in 0..LANES {
                unit[l] = sum[l].max(0.0);
            }
        }
        let (weights, biases) = second.split_at(2 * h);
        std::array::from_fn(|k| {
            let mut sum = biases[k];
            for (j, x) in self.hidden.iter().enumerate() {
                let w = &weights[j * 2 + k];
                for l in 0..LANES {
                    sum[l] += x[l] * w[l];
                }
            }
            sum.map(f32::tanh)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{policies, standard};
    use super::super::{MazeLife, WheelCost};
    use super::*;
    use crate::spec::{BUILTIN_MAZES, MazeFile, MazeSettings};
    use crate::task::maze::{FinalDistance, Target, ToTarget};

    fn same(a: &MazeLife, b: &MazeLife) -> bool {
        a.fitness.to_bits() == b.fitness.to_bits()
            && a.described == b.described
            && (a.stuck_steps, a.lived) == (b.stuck_steps, b.lived)
            && a.drive.speed.to_bits() == b.drive.speed.to_bits()
            && a.drive.effort_saved.to_bits() == b.drive.effort_saved.to_bits()
    }

    fn check<R: Reward>(maze: &MazeTask, genomes: &[Genome], starts: &[Pose], reward: &R) -> usize {
        let jobs: Vec<(&Genome, Pose)> = genomes.iter().zip(starts.iter().cycle().copied()).collect();
        let alone: Vec<MazeLife> = jobs.iter().map(|&(g, s)| maze.live_from(g, s, reward, false)).collect();
        let mut paths = 0;
        for path in VectorPath::ALL.into_iter().filter(|p| p.available()) {
            for n in [jobs.len(), 17, 5, 3] {
                let many = maze.live_many_on(path, &jobs[..n], reward);
                assert_eq!(many.len(), n);
                for (i, (a, b)) in alone.iter().zip(&many).enumerate() {
                    assert!(same(a, b), "{path:?}, {n} jobs, job {i}: {a:?} against {b:?}");
                }
            }
            paths += 1;
        }
        paths
    }

    #[test]
    fn every_vector_path_lives_each_episode_bit_for_bit() {
        let maze = standard(1000);
        let genomes = policies(300);
        assert!(check(&maze, &genomes, &[maze.start], &WheelCost) >= 1);
        // Lives that start elsewhere, and 250-step ones, in every built-in maze, ending at targets.
        for (name, text) in BUILTIN_MAZES {
            let file = MazeFile::parse(text, "builtin").unwrap();
            let maze = MazeTask::new(&file, &MazeSettings { episode_steps: 250, ..MazeSettings::default() });
            let starts = [maze.start, Pose { heading_rad: 0.3, ..maze.start }];
            check(&maze, &genomes[..120], &starts, &WheelCost);
            if let Some(target) = Target::of(&file) {
                check(&maze, &genomes[..120], &starts, &ToTarget(target));
                check(&maze, &genomes[..60], &starts, &FinalDistance(target));
            } else {
                panic!("{name} has a target");
            }
        }
    }
}
