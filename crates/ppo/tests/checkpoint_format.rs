//! The checkpoint sidecar's format: checkpoints already written, such as the shipped
//! policies, read back to the very same JSON.

use std::path::PathBuf;

use trinav_ppo::CheckpointMeta;

fn shipped(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../policies").join(name).join("model.json")
}

#[test]
fn a_shipped_training_sidecar_round_trips_to_identical_json() {
    let path = shipped("paper-standard");
    let text = std::fs::read_to_string(&path).unwrap();
    let meta: CheckpointMeta = serde_json::from_str(&text).unwrap();
    let st = meta.training.as_ref().expect("the shipped checkpoint holds its training state");
    assert!(st.progress.num_timesteps > 0 && !st.bookkeeping.ep_info.is_empty());
    // Same keys, same order, same numbers: what a resumed run writes next to an old file.
    assert!(
        serde_json::to_string_pretty(&meta).unwrap() == text,
        "{} changed on a round trip",
        path.display()
    );
}
