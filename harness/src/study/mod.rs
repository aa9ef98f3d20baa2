pub mod filter;
pub mod metrics;
pub mod series;
pub mod claims;
