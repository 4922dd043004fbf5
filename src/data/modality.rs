//! The two modalities a demonstration is recorded in (paper section II) and a pair of values,
//! one per modality.

use serde::{Deserialize, Serialize};

/// Signal names of the hand modality.
pub const HAND_COLUMNS: [&str; 3] = ["x1", "x2", "x3"];

/// What a demonstration's signals are: the joint angles read by the encoders, or the hand path
/// relative to the goal seen by the vision system. Each is learned as a model of its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Modality {
    /// theta: the arm's joint angles (rad; m for a prismatic joint), one signal per joint,
    /// named after the URDF's joints.
    Theta,
    /// x: the hand point relative to the goal marker (m).
    X,
}

impl Modality {
    /// Both, joint angles first (the order of every output).
    pub const ALL: [Modality; 2] = [Modality::Theta, Modality::X];

    /// `theta` or `x`: the name in file names, keys and messages.
    pub fn name(self) -> &'static str {
        match self {
            Modality::Theta => "theta",
            Modality::X => "x",
        }
    }

    /// The signal names (CSV columns after `t`) for an arm whose joints are `joints`.
    pub fn columns(self, joints: &[String]) -> Vec<String> {
        match self {
            Modality::Theta => joints.to_vec(),
            Modality::X => HAND_COLUMNS.iter().map(|c| c.to_string()).collect(),
        }
    }

    /// The unit of every signal.
    pub fn unit(self) -> &'static str {
        match self {
            Modality::Theta => "rad",
            Modality::X => "m, relative to the goal",
        }
    }
}

impl std::fmt::Display for Modality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per modality.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PerModality<T> {
    /// The joint angles'.
    pub theta: T,
    /// The hand path's.
    pub x: T,
}

impl<T> PerModality<T> {
    /// Each value from `f`, joint angles first.
    pub fn from_fn(mut f: impl FnMut(Modality) -> T) -> Self {
        let theta = f(Modality::Theta);
        Self {
            theta,
            x: f(Modality::X),
        }
    }

    /// Each value from `f`, joint angles first; the first error stops.
    pub fn try_from_fn<E>(mut f: impl FnMut(Modality) -> Result<T, E>) -> Result<Self, E> {
        let theta = f(Modality::Theta)?;
        Ok(Self {
            theta,
            x: f(Modality::X)?,
        })
    }

    /// The value of `m`.
    pub fn get(&self, m: Modality) -> &T {
        match m {
            Modality::Theta => &self.theta,
            Modality::X => &self.x,
        }
    }

    /// `f` of each value.
    pub fn map<U>(&self, mut f: impl FnMut(Modality, &T) -> U) -> PerModality<U> {
        PerModality::from_fn(|m| f(m, self.get(m)))
    }

    /// The modalities with their values, joint angles first.
    pub fn iter(&self) -> impl Iterator<Item = (Modality, &T)> {
        Modality::ALL.into_iter().map(move |m| (m, self.get(m)))
    }
}

impl<T> std::ops::Index<Modality> for PerModality<T> {
    type Output = T;
    fn index(&self, m: Modality) -> &T {
        self.get(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_columns_are_the_file_contract() {
        assert_eq!(Modality::Theta.name(), "theta");
        assert_eq!(Modality::X.to_string(), "x");
        let joints = ["shoulder".to_string(), "elbow".to_string()];
        assert_eq!(Modality::Theta.columns(&joints), joints);
        assert_eq!(Modality::X.columns(&joints), ["x1", "x2", "x3"]);
        assert_eq!(
            serde_json::to_string(&Modality::ALL).unwrap(),
            r#"["theta","x"]"#
        );
    }

    #[test]
    fn a_pair_is_built_and_read_in_modality_order() {
        let mut order = Vec::new();
        let p = PerModality::from_fn(|m| {
            order.push(m);
            m.columns(&["a".into(), "b".into(), "c".into(), "d".into()])
                .len()
        });
        assert_eq!(order, Modality::ALL);
        assert_eq!((p[Modality::Theta], p[Modality::X]), (4, 3));
        let doubled = p.map(|_, v| 2 * v);
        assert_eq!(doubled.iter().map(|(_, v)| *v).collect::<Vec<_>>(), [8, 6]);
        let failed: Result<PerModality<usize>, Modality> = PerModality::try_from_fn(Err);
        assert_eq!(failed.unwrap_err(), Modality::Theta);
    }
}
