//! Virtual power flows `p_A = (ᴬV_r − ᴬV)ᵀ(ᴬF_r − ᴬF)` at every frame (vdc-control.md §2.4,
//! issue 11 item 5): to be written.
