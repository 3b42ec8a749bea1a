//! The TUI's live campaign row is the record's summary: a campaign run by the TUI's campaign
//! service (on the pile test rig, `common::pile_rig`) reaches the Campaign pane through the event channel, and
//! the pane's statistics equal what `ffpick report --json` prints for the record it wrote.

use crate::common;

use crate::common::pile_rig::{FreqEstimator, PileRig, small_campaign};
use ffpick::app::Workspace;
use ffpick::tui::event::AppEvent;
use ffpick::tui::library_services::RealServices;
use ffpick::tui::rig_handle::{SharedRig, TappedRig};
use ffpick::tui::services::{CampaignCtx, Services};
use ffpick::tui::shared::ModelSlot;
use ffpick::tui::state::CampaignPhase;
use ffpick::tui::{App, handle_event};
use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

#[test]
fn the_campaign_pane_shows_what_report_json_prints() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("tui-campaign-row");
    let _ = std::fs::remove_dir_all(&root);
    let profile = small_campaign("m6-sim", 4, true);
    let mut app = App::new(profile.clone());
    let (tx, rx) = std::sync::mpsc::channel();
    let model = ModelSlot::default();
    model.set(Arc::new(FreqEstimator::new(&profile)));
    let rig = SharedRig::new(TappedRig::new(
        Box::new(PileRig::new(&profile)),
        tx.clone(),
        app.control.clone(),
    ));
    let ctx = CampaignCtx {
        trials: 4,
        estimation: true,
        seed: profile.campaign().seed,
        resume: None,
        profile: app.live_profile.clone(),
        model,
        control: app.control.clone(),
        events: tx,
        ask_bin: None,
    };
    app.campaign.phase = CampaignPhase::Starting;
    RealServices::at(Workspace::at(&root))
        .campaign(rig, &ctx)
        .unwrap();
    drop(ctx);
    let mut dir = None;
    for ev in rx.try_iter() {
        if let AppEvent::CampaignFinished { dir: d, .. } = &ev {
            dir = Some(d.clone());
        }
        handle_event(&mut app, ev);
    }
    let dir = dir.expect("the campaign finished");
    assert_eq!(
        app.campaign.phase,
        CampaignPhase::Finished { stopped: false }
    );
    let pane = app.campaign.tally.summary();
    assert_eq!(pane.trials, 4);
    assert!(pane.confusion.total() > 0, "{pane:?}");

    let out = common::run_ok(
        Command::new(env!("CARGO_BIN_EXE_ffpick"))
            .args(["report", "--json"])
            .arg(&dir),
    );
    let report = String::from_utf8(out.stdout).unwrap();
    assert_eq!(pane.to_json_line(), report.trim_end());
    // The full summary too (the JSON line leaves out the confusion matrix and the task ends).
    let record = ffpick::records::open(&dir).unwrap();
    assert_eq!(pane, record.summary());
}
