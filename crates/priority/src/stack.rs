//! Task sets (names for the columns of `K`) and stacks (ordered levels of tasks).

use crate::error::{Origin, PriorityError};
use crate::kappa::Kappa;

/// The soft tasks a prioritization knows, by name; a task's index is its column in `K` and its
/// slot in `rho`. Safety-critical tasks have no slack and are not part of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskSet {
    names: Vec<String>,
}

impl TaskSet {
    /// A task set from names, in column order.
    ///
    /// # Errors
    /// [`PriorityError::DuplicateTaskName`] when two names are equal.
    pub fn new<I, S>(names: I) -> Result<Self, PriorityError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let names: Vec<String> = names.into_iter().map(Into::into).collect();
        for (second, name) in names.iter().enumerate() {
            if let Some(first) = names[..second].iter().position(|n| n == name) {
                return Err(PriorityError::DuplicateTaskName {
                    name: name.clone(),
                    first,
                    second,
                });
            }
        }
        Ok(Self { names })
    }

    /// Number of tasks.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when there are no tasks.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The name of task `index`, if it exists.
    pub fn name(&self, index: usize) -> Option<&str> {
        self.names.get(index).map(String::as_str)
    }

    /// All names, in column order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The index (column) of the task called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Resolves `name`, reporting an unknown name as coming from `at`.
    pub(crate) fn resolve(&self, name: &str, at: Origin) -> Result<usize, PriorityError> {
        self.index_of(name)
            .ok_or_else(|| PriorityError::UnknownTask {
                at,
                task: name.to_owned(),
            })
    }

    /// A stack from levels of names (level 0 is the highest priority).
    ///
    /// # Errors
    /// [`PriorityError::UnknownTask`] for a name not in the set, [`PriorityError::DuplicateTask`]
    /// for a task listed twice.
    pub fn stack<L, S>(&self, levels: &[L]) -> Result<Stack, PriorityError>
    where
        L: AsRef<[S]>,
        S: AsRef<str>,
    {
        self.stack_at(levels, Origin::Stack)
    }

    pub(crate) fn stack_at<L, S>(&self, levels: &[L], at: Origin) -> Result<Stack, PriorityError>
    where
        L: AsRef<[S]>,
        S: AsRef<str>,
    {
        let mut indices = Vec::with_capacity(levels.len());
        for level in levels {
            let level: Result<Vec<usize>, _> = level
                .as_ref()
                .iter()
                .map(|name| self.resolve(name.as_ref(), at))
                .collect();
            indices.push(level?);
        }
        Stack::build(indices, self.len(), at, |i| self.names[i].clone())
    }
}

/// Where a task goes when it is inserted or moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Join existing level `i` (0 = highest): same priority as its tasks, no relation to them.
    Join(usize),
    /// A new level of its own placed at index `i` (`0..=n_levels`): above the level that had
    /// index `i`, below level `i - 1`. `NewLevel(n_levels)` is the new lowest level.
    NewLevel(usize),
    /// A new lowest level (the paper inserts `T_p` this way).
    Bottom,
}

/// An ordered list of levels, level 0 the highest priority; each level is a set of task indices.
///
/// A task on a higher level is relaxed less: `delta_i <= delta_j / kappa` for `i` above `j`.
/// Tasks on the same level have no relation. Tasks of the set that are not in the stack are
/// absent (not inserted). Empty levels are dropped.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stack {
    levels: Vec<Vec<usize>>,
    n_tasks: usize,
}

/// Why a change could not be applied to a stack (turned into a [`PriorityError`] by the caller).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Misfit {
    NotIn(usize),
    AlreadyIn(usize),
    Level { level: usize, n_levels: usize },
}

impl Stack {
    /// A stack from levels of task indices in `0..n_tasks`.
    ///
    /// # Errors
    /// [`PriorityError::TaskIndexOutOfRange`] or [`PriorityError::DuplicateTask`].
    pub fn from_indices(levels: Vec<Vec<usize>>, n_tasks: usize) -> Result<Self, PriorityError> {
        Self::build(levels, n_tasks, Origin::Stack, |i| i.to_string())
    }

    /// Validates `levels`; `name` spells a task in a duplicate error.
    fn build(
        levels: Vec<Vec<usize>>,
        n_tasks: usize,
        at: Origin,
        name: impl Fn(usize) -> String,
    ) -> Result<Self, PriorityError> {
        let mut seen = vec![false; n_tasks];
        for &index in levels.iter().flatten() {
            if index >= n_tasks {
                return Err(PriorityError::TaskIndexOutOfRange { at, index, n_tasks });
            }
            if std::mem::replace(&mut seen[index], true) {
                return Err(PriorityError::DuplicateTask {
                    at,
                    task: name(index),
                });
            }
        }
        let levels = levels.into_iter().filter(|l| !l.is_empty()).collect();
        Ok(Self { levels, n_tasks })
    }

    /// The stack with no task in it.
    pub fn empty(n_tasks: usize) -> Self {
        Self {
            levels: Vec::new(),
            n_tasks,
        }
    }

    /// The levels, highest priority first.
    pub fn levels(&self) -> &[Vec<usize>] {
        &self.levels
    }

    /// Size of the task set the indices refer to.
    pub fn n_tasks(&self) -> usize {
        self.n_tasks
    }

    /// The level of `task`, or `None` when it is not in the stack.
    pub fn level_of(&self, task: usize) -> Option<usize> {
        self.levels.iter().position(|l| l.contains(&task))
    }

    /// True when `task` is in the stack.
    pub fn contains(&self, task: usize) -> bool {
        self.level_of(task).is_some()
    }

    /// The paper's prioritization matrix (Section III-D): for every pair of consecutive levels
    /// and every `i` on the upper, `j` on the lower one, the row `delta_i - delta_j / kappa <= 0`.
    /// Returns `(K row-major, n_rows)`, `K` being `n_rows x n_tasks`. Well-formed by construction
    /// (`d_i = kappa^level(i)` is a certificate).
    ///
    /// # Errors
    /// [`PriorityError::InvalidKappa`] unless `kappa` is finite and `> 1`.
    pub fn chain_matrix(&self, kappa: f64) -> Result<(Vec<f64>, usize), PriorityError> {
        let kappa = Kappa::new(kappa)?;
        let n = self.n_tasks;
        let mut k = Vec::new();
        let mut n_rows = 0;
        for pair in self.levels.windows(2) {
            for &i in &pair[0] {
                for &j in &pair[1] {
                    let start = k.len();
                    k.resize(start + n, 0.0);
                    k[start + i] = 1.0;
                    k[start + j] = -kappa.inverse();
                    n_rows += 1;
                }
            }
        }
        Ok((k, n_rows))
    }

    fn check_slot(&self, slot: Slot) -> Result<(), Misfit> {
        let n_levels = self.levels.len();
        match slot {
            Slot::Join(level) if level >= n_levels => Err(Misfit::Level { level, n_levels }),
            Slot::NewLevel(level) if level > n_levels => Err(Misfit::Level { level, n_levels }),
            _ => Ok(()),
        }
    }

    fn place(&mut self, task: usize, slot: Slot) {
        match slot {
            Slot::Join(level) => self.levels[level].push(task),
            Slot::NewLevel(level) => self.levels.insert(level, vec![task]),
            Slot::Bottom => self.levels.push(vec![task]),
        }
    }

    /// Inserts an absent task at `slot`.
    pub(crate) fn insert(&mut self, task: usize, slot: Slot) -> Result<(), Misfit> {
        if self.contains(task) {
            return Err(Misfit::AlreadyIn(task));
        }
        self.check_slot(slot)?;
        self.place(task, slot);
        Ok(())
    }

    /// Removes a present task; a level left empty disappears.
    pub(crate) fn remove(&mut self, task: usize) -> Result<(), Misfit> {
        let level = self.level_of(task).ok_or(Misfit::NotIn(task))?;
        self.levels[level].retain(|&t| t != task);
        if self.levels[level].is_empty() {
            self.levels.remove(level);
        }
        Ok(())
    }

    /// Exchanges the levels of two present tasks.
    pub(crate) fn swap(&mut self, a: usize, b: usize) -> Result<(), Misfit> {
        let la = self.level_of(a).ok_or(Misfit::NotIn(a))?;
        let lb = self.level_of(b).ok_or(Misfit::NotIn(b))?;
        for (level, from, to) in [(la, a, b), (lb, b, a)] {
            for t in &mut self.levels[level] {
                if *t == from {
                    *t = to;
                    break;
                }
            }
        }
        Ok(())
    }

    /// Moves a present task to `slot`; the slot's index refers to the stack *after* the task
    /// has been taken out (and a level it leaves empty has disappeared).
    pub(crate) fn relocate(&mut self, task: usize, slot: Slot) -> Result<(), Misfit> {
        let mut without = self.clone();
        without.remove(task)?;
        without.check_slot(slot)?;
        without.place(task, slot);
        *self = without;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_example_chain_matrix() {
        // T1 > T3 > T2 (tasks 0, 2, 1): rows [1, 0, -1/k] and [0, -1/k, 1] (docs/method.md#priorities-the-matrix-k).
        let s = Stack::from_indices(vec![vec![0], vec![2], vec![1]], 3).unwrap();
        let (k, rows) = s.chain_matrix(2.0).unwrap();
        assert_eq!(rows, 2);
        assert_eq!(k, vec![1.0, 0.0, -0.5, 0.0, -0.5, 1.0]);
    }

    #[test]
    fn mutations_follow_the_documented_slots() {
        let mut s = Stack::from_indices(vec![vec![0], vec![1, 2]], 4).unwrap();
        s.insert(3, Slot::NewLevel(1)).unwrap();
        assert_eq!(s.levels(), &[vec![0], vec![3], vec![1, 2]]);
        s.swap(0, 2).unwrap();
        assert_eq!(s.levels(), &[vec![2], vec![3], vec![1, 0]]);
        // Moving the only task of level 0 to Join(0) joins what was level 1 (indices after removal).
        s.relocate(2, Slot::Join(0)).unwrap();
        assert_eq!(s.levels(), &[vec![3, 2], vec![1, 0]]);
        s.remove(3).unwrap();
        s.remove(2).unwrap();
        assert_eq!(s.levels(), &[vec![1, 0]]);
        assert_eq!(s.remove(2), Err(Misfit::NotIn(2)));
        assert_eq!(s.insert(1, Slot::Bottom), Err(Misfit::AlreadyIn(1)));
        assert_eq!(
            s.insert(2, Slot::Join(1)),
            Err(Misfit::Level {
                level: 1,
                n_levels: 1
            })
        );
    }

    #[test]
    fn bad_stacks_are_typed_errors() {
        let e = Stack::from_indices(vec![vec![0], vec![0]], 2).unwrap_err();
        assert_eq!(
            e,
            PriorityError::DuplicateTask {
                at: Origin::Stack,
                task: "0".into()
            }
        );
        let e = Stack::from_indices(vec![vec![5]], 2).unwrap_err();
        assert_eq!(
            e,
            PriorityError::TaskIndexOutOfRange {
                at: Origin::Stack,
                index: 5,
                n_tasks: 2
            }
        );
        let set = TaskSet::new(["a", "b"]).unwrap();
        let e = set.stack(&[vec!["a"], vec!["b", "a"]]).unwrap_err();
        assert_eq!(
            e,
            PriorityError::DuplicateTask {
                at: Origin::Stack,
                task: "a".into()
            }
        );
        let e = set.stack(&[vec!["c"]]).unwrap_err();
        assert_eq!(
            e,
            PriorityError::UnknownTask {
                at: Origin::Stack,
                task: "c".into()
            }
        );
        assert!(matches!(
            TaskSet::new(["a", "a"]),
            Err(PriorityError::DuplicateTaskName {
                first: 0,
                second: 1,
                ..
            })
        ));
    }
}
