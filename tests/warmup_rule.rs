//! The default warm-up rule (docs/API.md, `defaultWarmup`): a scenario
//! without a warm-up takes min(20 s, duration / 5); an explicit one is
//! kept, and one at or beyond the duration is still refused at `warmup`.
use mbkf::experiment::monitor::NativeClock;
use mbkf::experiment::run::run;
use mbkf::experiment::scenario::{default_warmup, Scenario};

/// A run of `s` (its checks first): Ok, or the problems' text.
fn check(s: &Scenario) -> Result<(), String> {
    run(s, 2, &mut NativeClock::default())
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn the_rule_is_the_papers_20_s_or_a_fifth_of_a_shorter_run() {
    assert_eq!(default_warmup(180.0), 20.0);
    assert_eq!(default_warmup(100.0), 20.0);
    assert_eq!(default_warmup(12.0), 12.0 / 5.0);
    assert_eq!(default_warmup(10.0), 2.0);
    assert_eq!(Scenario::default().warmup, 20.0);
}

#[test]
fn a_scenario_without_a_warmup_takes_the_rule_of_its_duration() {
    let short = Scenario::parse(r#"{"mechanism":"pendulum","duration":12}"#).unwrap();
    assert_eq!(short.warmup, 2.4);
    assert_eq!(check(&short), Ok(()), "a 12 s run is accepted and runs");
    assert_eq!(Scenario::parse("{}").unwrap().warmup, 20.0);
    assert_eq!(Scenario::parse(r#"{"duration":60}"#).unwrap().warmup, 12.0);
}

#[test]
fn an_explicit_warmup_is_kept_and_one_too_long_is_refused_at_its_field() {
    let kept = Scenario::parse(r#"{"duration":12,"warmup":5}"#).unwrap();
    assert_eq!(kept.warmup, 5.0);
    let long = Scenario::parse(r#"{"duration":12,"warmup":20}"#).unwrap();
    let err = check(&long).unwrap_err();
    assert!(err.contains("warmup"), "{err}");
}
