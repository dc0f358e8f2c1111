//! Serving what `watch` computes to clients that ask for it over the network: the live map of
//! `watch --http` ([`map`]) over the little HTTP/1.1 it needs ([`http`]), each update kept as
//! a [`frame::Frame`]. What is served is
//! written by `output/`; this module only holds the sockets.

pub mod frame;
pub mod http;
pub mod map;
