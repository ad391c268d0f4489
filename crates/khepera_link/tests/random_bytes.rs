//! Random bytes never panic the decoders, and never make the session lose a
//! clean reply that follows them (property tests).

use khepera_link::protocol::{Command, Reply};
use khepera_link::session::Session;
use khepera_link::virtual_robot::VirtualKhepera;
use proptest::prelude::*;

proptest! {
    #[test]
    fn the_session_survives_any_bytes_and_resynchronises(noise in proptest::collection::vec(any::<u8>(), 0..400)) {
        let mut s = Session::new(0.2, 2);
        let (mut out, mut done) = (vec![], vec![]);
        s.request(Command::ReadSpeed, 0.0, &mut out);
        let _ = s.receive(&noise, 0.01, &mut out, &mut done);
        if done.is_empty() {
            // A terminator, then a clean reply: it completes the request.
            let _ = s.receive(b"\r\ne,3,4\r\n", 0.02, &mut out, &mut done);
            prop_assert!(done.contains(&(Command::ReadSpeed, Reply::Speed(3, 4))), "{:?}", done);
        }
    }

    #[test]
    fn reply_and_command_parsers_return_errors_not_panics(line in "\\PC{0,60}") {
        let _ = Reply::parse(&line);
        let _ = Command::parse(&line);
    }

    #[test]
    fn the_virtual_robot_answers_every_line_with_one_reply(line in "[A-Za-z0-9,\\- ]{0,40}") {
        let mut v = VirtualKhepera::new(&operant_sim::Scenario::builtin("khepera_cluttered").unwrap(), 1, true);
        let mut out = vec![];
        v.handle(&line, &mut out);
        let text = String::from_utf8(out).unwrap();
        prop_assert!(text.ends_with("\r\n") && text.matches("\r\n").count() == 1, "{:?}", text);
        prop_assert!(Reply::parse(text.trim_end()).is_ok(), "{:?}", text);
    }
}
