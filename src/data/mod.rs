//! Track data: TrajAir scene files and the per-aircraft histories taken from them.

pub mod history;
pub mod scene_file;

pub use history::{select_histories, Selection, Skipped};
pub use scene_file::{Row, SceneFile};
