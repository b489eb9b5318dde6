//! The observer: errorEKF with optional ML adaptation and shaping filter.

pub mod window;
