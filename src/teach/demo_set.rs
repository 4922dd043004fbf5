use super::{Demonstration, TeachError, Teacher};
use crate::progress::Progress;
use rayon::prelude::*;

/// The demonstrations of one run: those learning sees, one more of the task held out (the
/// recognition must accept it) and one of the other task (the recognition must reject it).
#[derive(Debug, Clone)]
pub struct DemoSet {
    /// `[demonstrations] count` demonstrations, numbered from 1: the training set.
    pub train: Vec<Demonstration>,
    /// The next demonstration of the same teacher (number count + 1).
    pub held_out: Demonstration,
    /// Demonstration 1 of the other task, by a teacher of its own
    /// ([`seed::other_task`]).
    pub other: Demonstration,
}

impl DemoSet {
    /// `teacher` demonstrates count + 1 times and a teacher of the other task once, in
    /// parallel (each demonstration has its own random streams, so the set does not depend on
    /// the thread count); `progress` advances once per demonstration.
    pub fn teach(teacher: &Teacher, progress: &dyn Progress) -> Result<Self, TeachError> {
        let scenario = teacher.scenario();
        let count = scenario.demonstrations.count;
        let other_teacher = Teacher::new(&scenario.other_task_scenario())?;
        let mut all: Vec<Demonstration> = (1..=count + 2)
            .into_par_iter()
            .map(|i| {
                let d = if i <= count + 1 {
                    teacher.demonstrate(i)
                } else {
                    other_teacher.demonstrate(1)
                };
                progress.advance();
                d
            })
            .collect::<Result<_, _>>()?;
        let other = all.pop().expect("count + 2 demonstrations");
        let held_out = all.pop().expect("count + 1 demonstrations");
        Ok(Self {
            train: all,
            held_out,
            other,
        })
    }

    /// How many demonstrations [`DemoSet::teach`] gives for `count` training ones.
    pub fn size(count: usize) -> usize {
        count + 2
    }

    /// Every demonstration the teachers gave: the training set, the held-out one, the other
    /// task's.
    pub fn all(&self) -> impl Iterator<Item = &Demonstration> {
        self.train.iter().chain([&self.held_out, &self.other])
    }

    /// The training set's mean duration (s): how long a reproduction lasts.
    pub fn mean_duration_s(&self) -> f64 {
        self.train.iter().map(|d| d.summary.duration_s).sum::<f64>() / self.train.len() as f64
    }
}
