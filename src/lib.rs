//! quadctl
