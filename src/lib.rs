//! latchfem: verification suite for the contact model of a latching MEMS
//! shock sensor (CLI, studies, analytical contact laws and the dynamic latch
//! model). The finite-element library lives in the `fem` crate.

pub mod bench;
pub mod campaign;
pub mod cli;
pub mod contact_law;
pub mod experiment;
pub mod export_ccx;
pub mod fig9;
pub mod hugepages;
pub mod latch;
pub mod law;
pub mod plot;
pub mod scene;
pub mod study;
pub mod sysinfo;
pub mod verify;
