//! Topics that carry state — the latest posterior summary, the committed plan, the simulator's
//! report — published so that a subscriber who joins late gets the current value at once, and
//! one who missed a sample is told.
//!
//! The publisher is zenoh-ext's `AdvancedPublisher`: it keeps the latest [`CACHE_DEPTH`]
//! samples for history queries, numbers its samples and sends a heartbeat with the last
//! number every [`HEARTBEAT`], and declares a liveliness token so that subscribers find it.
//! What it puts is an ordinary sample: a plain subscriber receives the same stream and simply
//! has no history. Everything it declares besides the samples lives under the key's
//! `@adv/pub/…` suffix (`@adv` is a verbatim chunk, so `huddle/**` never matches it).
//!
//! [`subscriber`] is the other end: history from publishers that appear late (after the
//! subscriber, or after a link comes back), recovery by heartbeat, and a miss listener.

use std::time::Duration;

use zenoh::Session;
use zenoh::handlers::FifoChannelHandler;
use zenoh::sample::Sample;
use zenoh_ext::{
    AdvancedPublisher, AdvancedPublisherBuilderExt, AdvancedSubscriber, AdvancedSubscriberBuilderExt, CacheConfig,
    HistoryConfig, MissDetectionConfig, RecoveryConfig,
};

/// How many samples a state publisher keeps for late joiners. Each of these topics is a state
/// that the next sample replaces, so the latest is what anyone needs.
pub const CACHE_DEPTH: usize = 1;

/// How often a state publisher says which sample it put last. A subscriber that missed some
/// learns it within this period after its link is back.
pub const HEARTBEAT: Duration = Duration::from_millis(500);

/// Declares the state publisher on `key`, a non-wildcard key such as `huddle/m/posterior`.
pub async fn publisher(session: &Session, key: String) -> zenoh::Result<AdvancedPublisher<'static>> {
    session
        .declare_publisher(key)
        .cache(CacheConfig::default().max_samples(CACHE_DEPTH))
        .sample_miss_detection(MissDetectionConfig::default().heartbeat(HEARTBEAT))
        .publisher_detection()
        .await
}

/// A subscriber to state topics on `key` (wildcards allowed: `huddle/*/posterior`) that gets
/// each matching publisher's cached samples when it finds the publisher — at declaration, or
/// later when either side joins or a link comes back — and asks for what a heartbeat shows it
/// missed. Its `sample_miss_listener` reports what could not be recovered.
pub async fn subscriber(session: &Session, key: String) -> zenoh::Result<AdvancedSubscriber<FifoChannelHandler<Sample>>> {
    session
        .declare_subscriber(key)
        .history(HistoryConfig::default().detect_late_publishers())
        .recovery(RecoveryConfig::default().heartbeat())
        .subscriber_detection()
        .await
}
