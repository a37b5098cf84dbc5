//! `guidance_node` (node `los_guidance`): adaptive LOS guidance with ocean
//! current estimation over ROS 2, a managed (lifecycle) node. `--help`
//! lists its topics and parameters.

fn main() {
    use adaptive_los::shell::{exit_with, guidance_main};
    exit_with("guidance_node", guidance_main(std::env::args()))
}
