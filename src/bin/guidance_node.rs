//! `guidance_node` (node `los_guidance`): adaptive LOS guidance with ocean
//! current estimation over ROS 2, a managed (lifecycle) node. `--help`
//! lists its topics and parameters.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

fn main() {
    use adaptive_los::shell::{exit_with, guidance_main};
    exit_with("guidance_node", guidance_main(std::env::args()))
}
