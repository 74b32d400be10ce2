//! The compass drivers' test binary (attitude.md): the DMC and HMR3000 decoders, commands,
//! formulas, re-assembly, split invariance and the port pipeline.

#[path = "../attitude_support/mod.rs"]
mod attitude_support;

mod commands;
mod dmc;
mod formulas;
mod hmr3000;
mod pipeline;
mod reassembly;
mod split;
