//! Valve, chamber and friction physics (vdc-control.md §2.6, §3.2–3.4): to be written.
