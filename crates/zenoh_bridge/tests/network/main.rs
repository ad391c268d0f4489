//! The service over zenoh on loopback, one test binary for the three files
//! (each binary that links zenoh costs about 35 s to build): the whole loop
//! (`distributed`), a fleet in one process (`fleet`), the built-in storage
//! manager (`storage_manager`).

mod distributed;
mod fleet;
mod storage_manager;
