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
mod discard_undo;
mod docs;
mod estimate_dataset;
mod estimate_model;
mod files_inputs;
mod files_locks;
mod files_proptest;
mod files_records;
mod files_util;
mod model_files;
mod model_rollback;
mod own_cell_data;
mod report_breakdown;
mod report_labels;
mod shard_cli;
mod train_refuses;
