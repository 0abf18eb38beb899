//! One cylinder's actuator-level control tick (vdc-control.md §2.6): to be written.
