//! Campaigns: one scenario over randomized conditions, many runs, a measured success rate.
//!
//! A campaign file ([`Campaign`]) names a base scenario, fixed overrides and distributions
//! over scenario fields by dotted path ([`FieldPath`]). Each run is planned from the campaign
//! seed and its index alone ([`plan_run`]), carried out on a fresh backend from a
//! [`BackendFactory`] ([`execute_runs`], parallel), and written as one [`RunRow`] of
//! `runs.csv`; [`Report`] summarises the rows (success rate with its Wilson interval, stop
//! reasons, drops, Qc drop quantiles); an unmet row names its first event that went wrong
//! ([`first_event`]). [`Store`] owns the output folder (manifest, resume, shards) and
//! [`merge`] combines the folders of a campaign's shards.

mod execute;
mod explain;
mod path;
mod report;
mod row;
mod sample;
mod spec;
mod store;

pub use execute::{BackendFactory, Halt, OpenFailure, execute_run, execute_runs};
pub use explain::{FirstEvent, FirstEventKind, first_event};
pub use path::{FieldPath, PathError, Segment};
pub use report::{
    Quantiles, Report, Throughput, failure_kind, peak_rss_mib, quantile, wilson_interval,
};
pub use row::{
    OUTCOME_COLUMNS, QualityOutcome, RowAppender, RowsError, RunResult, RunRow, RunStatus, header,
    read_rows, write_rows,
};
pub use sample::{RunPlan, format_value, plan_run};
pub use spec::{
    Campaign, CampaignError, Distribution, Varied, base_scenario, fingerprint, parse_campaign,
};
pub use store::{
    InOrder, MANIFEST, Manifest, Merged, Opened, REPORT, ROWS, Shard, Store, StoreError, merge,
    write_outputs,
};
