//! Integration tests, one binary per area (each binary links the whole crate once):
//! the command line and the files it writes: campaigns, records, reports, datasets, models, training.

#[path = "../common/mod.rs"]
mod common;

mod bench_cli;
mod campaign_cli;
mod campaign_records;
mod cell_cli;
mod cli_profiles;
mod compare_cli;
mod dataset_manifest;
mod docs;
mod estimate_dataset;
mod estimate_model;
mod model_files;
mod report_breakdown;
mod shard_cli;
mod train_refuses;
