//! Random bytes never panic the SLCAN decoder or the profiles, and a clean
//! frame after any noise and a terminator still comes through.

use can_link::frame::CanFrame;
use can_link::profile::{Agilex, Odrive, Profile};
use can_link::slcan::{Decoder, Event, encode};
use proptest::prelude::*;

proptest! {
    #[test]
    fn slcan_resynchronises_after_any_noise(noise in proptest::collection::vec(any::<u8>(), 0..300)) {
        let mut d = Decoder::default();
        let mut ev = vec![];
        d.push(&noise, &mut ev);
        ev.clear();
        let f = CanFrame::new(0x211, &[1, 2, 3]);
        let mut line = b"\r".to_vec();
        encode(&f, &mut line);
        d.push(&line, &mut ev);
        prop_assert!(ev.contains(&Event::Frame(f)), "{:?}", ev);
    }

    #[test]
    fn profiles_take_any_frame(id in 0u16..0x800, data in proptest::collection::vec(any::<u8>(), 0..9)) {
        let f = CanFrame::new(id, &data);
        let _ = Agilex::default().on_frame(&f);
        let _ = Odrive::new((0, 1), 0.1, (1.0, -1.0)).on_frame(&f);
    }
}
