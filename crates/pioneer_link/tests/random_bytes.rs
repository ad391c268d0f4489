//! Random bytes never panic the framer, the client, the SIP parser or the
//! virtual robot, and a clean packet after noise is still found.

use pioneer_link::client::{Client, Event};
use pioneer_link::packet::{Decoder, frame};
use pioneer_link::sip::Sip;
use pioneer_link::virtual_robot::VirtualPioneer;
use proptest::prelude::*;

proptest! {
    #[test]
    fn the_framer_resynchronises_after_any_noise(noise in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut d = Decoder::default();
        let mut out = vec![];
        d.push(&noise, &mut out);
        out.clear();
        // A long enough run of a valid packet always gets through.
        let mut good = vec![];
        for _ in 0..90 {
            frame(&[0x0B, 0x3B, 0x2C, 0x01], &mut good);
        }
        d.push(&good, &mut out);
        prop_assert!(out.iter().any(|p| p == &[0x0B, 0x3B, 0x2C, 0x01]));
    }

    #[test]
    fn the_client_and_the_sip_parser_survive_any_bytes(noise in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut c = Client::default();
        let (mut out, mut ev) = (vec![], Vec::<Event>::new());
        c.start(0.0, &mut out);
        let _ = c.receive(&noise, 0.1, &mut out, &mut ev);
        let _ = c.poll(1.0, &mut out);
        let _ = Sip::parse(&noise);
    }

    #[test]
    fn the_virtual_robot_survives_any_packet(data in proptest::collection::vec(any::<u8>(), 0..60)) {
        let mut v = VirtualPioneer::new(&operant_sim::Scenario::builtin("pioneer_lab").unwrap(), 1, true);
        let mut out = vec![];
        for d in [[0u8].as_slice(), &[1], &[2], &[1], &data] {
            v.handle(d, 0.0, &mut out);
        }
        v.tick(0.5, &mut out);
    }
}
