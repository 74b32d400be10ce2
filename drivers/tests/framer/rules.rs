//! The framer rules of novatel.md §1.11 on small synthetic streams: sync forms, responses, prompts,
//! bad input (oversized lengths, truncation, garbage, bad CRCs), resynchronisation, end of input and
//! link loss, bounded memory.

use crate::framer_support;
use crate::framer_support::{
    Owned, ascii_line, assert_accounts_for, frame_bytewise, frame_chunked, frame_whole, long_frame,
    nmea_line, oem3_frame, short_frame,
};
use packmap_drivers::novatel::frame::{Event, Format, ResponseForm};
use packmap_drivers::novatel::framer::{Framer, MAX_FRAME, MAX_UNKNOWN_RUN};

fn kinds(framed: &framer_support::Framed) -> Vec<String> {
    framed
        .events
        .iter()
        .map(|e| match e {
            Owned::Frame { format, bytes, .. } => format!("{format:?}:{}", bytes.len()),
            Owned::Response { form, bytes, .. } => format!("Response{form:?}:{}", bytes.len()),
            Owned::Prompt { bytes, .. } => {
                format!("Prompt:{}", String::from_utf8_lossy(bytes).escape_debug())
            }
            Owned::Unknown { bytes, .. } => format!("Unknown:{}", bytes.len()),
        })
        .collect()
}

/// Frames whole and byte by byte, checks both agree and account for every byte, returns the kinds.
fn frame_checked(data: &[u8]) -> (Vec<String>, u64) {
    let whole = frame_whole(data);
    assert_accounts_for(data, &whole);
    assert_eq!(
        frame_bytewise(data),
        whole,
        "byte-at-a-time differs from whole"
    );
    (kinds(&whole), whole.crc_errors)
}

#[test]
fn every_sync_form_is_recognised() {
    let pieces = [
        ("Binary", long_frame(42, 0x00, &[7; 72])),
        ("ShortBinary", short_frame(508, &[1; 88])),
        ("Oem3Binary", oem3_frame(32, &[3; 900])),
        (
            "Ascii",
            ascii_line(
                '#',
                "BESTPOSA,COM1,0,80.0,FINESTEERING,1562,1.000,00000000,6145,4807;SOL_COMPUTED",
                "\r\n",
            ),
        ),
        (
            "ShortAscii",
            ascii_line('%', "INSPVASA,2101,148472.900;1,2,3", "\r\n"),
        ),
        (
            "Nmea",
            nmea_line("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
        ),
    ];
    let data: Vec<u8> = pieces.iter().flat_map(|(_, bytes)| bytes.clone()).collect();
    let (kinds, crc_errors) = frame_checked(&data);
    assert_eq!(crc_errors, 0);
    let expected: Vec<String> = pieces
        .iter()
        .map(|(kind, bytes)| format!("{kind}:{}", bytes.len()))
        .collect();
    assert_eq!(kinds, expected);
}

#[test]
fn responses_in_all_three_forms() {
    let pieces = [
        ("ResponseAbbreviated", b"<OK\r\n".to_vec()),
        (
            "ResponseAbbreviated",
            b"<ERROR:Invalid Message ID\r\n".to_vec(),
        ),
        (
            "ResponseAscii",
            ascii_line(
                '#',
                "LOGR,COM1,0,80.0,UNKNOWN,0,0.000,00000000,92b2,0;OK",
                "\r\n",
            ),
        ),
        // `_N` suffix (novatel.md §1.3/§1.7): the name minus the suffix ends in R.
        (
            "ResponseAscii",
            ascii_line(
                '#',
                "LOGR_2,COM1,0,80.0,UNKNOWN,0,0.000,00000000,92b2,0;OK",
                "\n",
            ),
        ),
        ("ResponseBinary", long_frame(1, 0x80, b"\x01\x00\x00\x00OK")),
        // A log whose name minus `_N` ends in A is a frame.
        (
            "Ascii",
            ascii_line(
                '#',
                "BESTPOSA_2,COM1,0,80.0,UNKNOWN,0,0.000,00000000,92b2,0;X",
                "\r\n",
            ),
        ),
        // An `R` inside the body or in `_N` does not make a response.
        (
            "Ascii",
            ascii_line(
                '#',
                "TIMEA,COM1,0,80.0,UNKNOWN,0,0.000,00000000,92b2,0;R",
                "\r\n",
            ),
        ),
    ];
    let data: Vec<u8> = pieces.iter().flat_map(|(_, bytes)| bytes.clone()).collect();
    let (kinds, crc_errors) = frame_checked(&data);
    assert_eq!(crc_errors, 0);
    let expected: Vec<String> = pieces
        .iter()
        .map(|(kind, bytes)| format!("{kind}:{}", bytes.len()))
        .collect();
    assert_eq!(kinds, expected);
}

#[test]
fn crlf_around_ok_is_unknown_and_prompts_end_at_their_bracket() {
    // The real OEMV pattern (novatel.md §4.3, §7): each reply is `\r\n<OK\r\n[USB1]`.
    let data = b"\r\n<OK\r\n[USB1]\r\n<OK\r\n[USB1]";
    let (kinds, _) = frame_checked(data);
    assert_eq!(
        kinds,
        [
            "Unknown:2",
            "ResponseAbbreviated:5",
            "Prompt:[USB1]",
            "Unknown:2",
            "ResponseAbbreviated:5",
            "Prompt:[USB1]"
        ]
    );
    // The LF-only form of `oem7_bestutm_responses.gps`.
    let data = b"\n<OK\n[USB1]\n<OK\n[ICOM1]";
    let (kinds, _) = frame_checked(data);
    assert_eq!(
        kinds,
        [
            "Unknown:1",
            "ResponseAbbreviated:4",
            "Prompt:[USB1]",
            "Unknown:1",
            "ResponseAbbreviated:4",
            "Prompt:[ICOM1]"
        ]
    );
}

#[test]
fn a_prompt_is_handed_out_without_waiting_for_more_input() {
    // A prompt is often the last thing the receiver sends for a while (the answer to a probe).
    let mut framer = Framer::new();
    framer.push(b"\r\n<OK\r\n[COM1]");
    let mut prompt = None;
    while let Some(event) = framer.next_event() {
        if let Event::Prompt(span) = event {
            prompt = Some((span.offset, span.bytes.to_vec()));
        }
    }
    assert_eq!(prompt, Some((7, b"[COM1]".to_vec())));
    framer.push(b"Com1>");
    assert!(matches!(framer.next_event(), Some(Event::Prompt(span)) if span.bytes == b"Com1>"));
}

#[test]
fn oem3_prompts_any_case() {
    let data = b"Com1>\r\nCOM2>com1>\rX";
    let (kinds, _) = frame_checked(data);
    assert_eq!(
        kinds,
        [
            "Prompt:Com1>",
            "Unknown:2",
            "Prompt:COM2>",
            "Prompt:com1>",
            "Unknown:2"
        ]
    );
    // `com3>` is not a MiLLennium prompt (novatel.md §6.1 matches `com[12]>`).
    let (kinds, _) = frame_checked(b"com3>");
    assert_eq!(kinds, ["Unknown:5"]);
}

#[test]
fn other_angle_brackets_and_brackets_are_unknown() {
    // `<NAME ` abbreviated logs are unknown (novatel.md §1.11), and so are malformed prompts.
    let data = b"<BESTPOS COM1 0 80.0\r\n<     SOL_COMPUTED\r\n[com1][]<O";
    let (kinds, crc_errors) = frame_checked(data);
    assert_eq!(crc_errors, 0);
    assert_eq!(kinds, [format!("Unknown:{}", data.len())]);
}

#[test]
fn an_ok_whose_line_end_was_lost_does_not_swallow_the_next_frame() {
    let frame = long_frame(42, 0, &[0x0A; 72]);
    let mut data = b"<OK\r".to_vec();
    data.extend(&frame);
    let (kinds, _) = frame_checked(&data);
    assert_eq!(kinds, ["Unknown:4", "Binary:104"]);
}

#[test]
fn unknown_ids_are_frames() {
    let data = long_frame(65000, 0, &[1, 2, 3]);
    let (kinds, _) = frame_checked(&data);
    assert_eq!(kinds, ["Binary:35"]);
}

#[test]
fn identical_frames_are_separate_frames() {
    let frame = long_frame(43, 0, &[9; 48]);
    let data = [frame.clone(), frame.clone(), frame].concat();
    let (kinds, _) = frame_checked(&data);
    assert_eq!(kinds, ["Binary:80", "Binary:80", "Binary:80"]);
}

#[test]
fn bad_crc_counts_one_error_and_resynchronises_one_byte_later() {
    let good = long_frame(42, 0, &[5; 72]);
    let mut bad = long_frame(42, 0, &[5; 72]);
    bad[50] ^= 0x01;
    let data = [bad.clone(), good.clone()].concat();
    let (kinds, crc_errors) = frame_checked(&data);
    assert_eq!(crc_errors, 1);
    assert_eq!(kinds, ["Unknown:104", "Binary:104"]);

    // A frame hidden inside the claimed span of a bad one is found (advance one byte, rule 3).
    let inner = long_frame(101, 0, &[1; 44]);
    let mut outer = long_frame(42, 0, &[0; 200]);
    outer[40..40 + inner.len()].copy_from_slice(&inner);
    outer[150] ^= 0xFF; // break the outer CRC, outside the inner frame (40..116)
    let (kinds, crc_errors) = frame_checked(&outer);
    assert_eq!(crc_errors, 1);
    assert_eq!(
        kinds,
        [
            "Unknown:40",
            "Binary:76",
            format!("Unknown:{}", outer.len() - 40 - 76).as_str()
        ]
    );
}

#[test]
fn overlapping_sync_bytes() {
    let frame = long_frame(42, 0, &[5; 72]);
    let data = [&[0xAA, 0xAA, 0x44, 0xAA, 0x44, 0x12][..], &frame].concat();
    let (kinds, crc_errors) = frame_checked(&data);
    assert_eq!(crc_errors, 0);
    assert_eq!(kinds, ["Unknown:6", "Binary:104"]);
}

#[test]
fn oversized_and_undersized_length_fields_are_unknown_without_crc_errors() {
    let frame = long_frame(42, 0, &[5; 72]);
    // Header length below 28; total above 0x8000 (long, and OEM3 byte count); OEM3 count below 12.
    let mut small_header = frame.clone();
    small_header[3] = 27;
    let mut huge = frame.clone();
    huge[8..10].copy_from_slice(&0x7FE0u16.to_le_bytes());
    let mut oem3_huge = oem3_frame(32, &[1; 20]);
    oem3_huge[8..12].copy_from_slice(&0x8001u32.to_le_bytes());
    let mut oem3_tiny = oem3_frame(32, &[1; 20]);
    oem3_tiny[8..12].copy_from_slice(&11u32.to_le_bytes());
    for bad in [small_header, huge, oem3_huge, oem3_tiny] {
        let data = [bad.clone(), frame.clone()].concat();
        let (kinds, crc_errors) = frame_checked(&data);
        assert_eq!(crc_errors, 0, "{:02x?}", &bad[..12]);
        assert_eq!(
            kinds,
            [format!("Unknown:{}", bad.len()), "Binary:104".to_string()],
            "{:02x?}",
            &bad[..12]
        );
    }
}

#[test]
fn largest_frame_is_accepted_and_one_more_byte_is_not() {
    let body_len = MAX_FRAME - 28 - 4;
    let largest = long_frame(43, 0, &vec![0x55; body_len]);
    assert_eq!(largest.len(), MAX_FRAME);
    let (kinds, _) = frame_checked(&largest);
    assert_eq!(kinds, [format!("Binary:{MAX_FRAME}")]);

    let mut line = ascii_line(
        '#',
        &format!("RANGEA,COM1;{}", "1".repeat(MAX_FRAME - 24)),
        "\r\n",
    );
    assert_eq!(line.len(), MAX_FRAME);
    let (kinds, _) = frame_checked(&line);
    assert_eq!(kinds, [format!("Ascii:{MAX_FRAME}")]);
    line.insert(5, b'2');
    let (kinds, crc_errors) = frame_checked(&line);
    assert_eq!(
        crc_errors, 0,
        "a line without LF within 0x8000 bytes is not a complete candidate"
    );
    assert!(kinds.iter().all(|k| k.starts_with("Unknown")), "{kinds:?}");
}

#[test]
fn truncated_frames_at_end_of_input_are_unknown() {
    let frame = long_frame(723, 0, &[3; 144]);
    let line = ascii_line(
        '#',
        "TIMEA,COM1,0,80.0,FINESTEERING,1562,1.000,00000000,9924,4807;VALID",
        "\r\n",
    );
    for truncated in [
        &frame[..13],
        &frame[..2],
        &frame[..frame.len() - 1],
        &line[..line.len() - 1],
        &line[..20],
        b"<OK",
        b"<ERR",
        b"$GPGGA,1",
    ] {
        let data = [long_frame(42, 0, &[1; 72]).as_slice(), truncated].concat();
        let (kinds, crc_errors) = frame_checked(&data);
        assert_eq!(crc_errors, 0, "{truncated:02x?}");
        assert_eq!(
            kinds,
            [
                "Binary:104".to_string(),
                format!("Unknown:{}", truncated.len())
            ],
            "{truncated:02x?}"
        );
    }
}

#[test]
fn garbage_inside_ascii_frames_fails_the_crc() {
    let mut line = ascii_line(
        '#',
        "BESTPOSA,COM1,0,80.0,FINESTEERING,1562,1.000,00000000,6145,4807;SOL_COMPUTED",
        "\r\n",
    );
    line.insert(30, 0x00);
    let next = nmea_line("GPZDA,1,2,3");
    let data = [line.clone(), next.clone()].concat();
    let (kinds, crc_errors) = frame_checked(&data);
    assert_eq!(crc_errors, 1);
    assert_eq!(
        kinds,
        [
            format!("Unknown:{}", line.len()),
            format!("Nmea:{}", next.len())
        ]
    );
}

#[test]
fn a_lost_line_end_is_recovered_at_the_next_sync() {
    let first = ascii_line(
        '#',
        "TIMEA,COM1,0,80.0,FINESTEERING,1562,1.000,00000000,9924,4807;VALID",
        "",
    );
    let second = ascii_line(
        '#',
        "TIMEA,COM1,0,80.0,FINESTEERING,1562,2.000,00000000,9924,4807;VALID",
        "\r\n",
    );
    let data = [first.clone(), second.clone()].concat();
    let (kinds, crc_errors) = frame_checked(&data);
    assert_eq!(crc_errors, 1);
    assert_eq!(
        kinds,
        [
            format!("Unknown:{}", first.len()),
            format!("Ascii:{}", second.len())
        ]
    );
}

#[test]
fn finish_marks_a_link_loss_and_the_stream_continues() {
    let frame = long_frame(42, 0, &[1; 72]);
    let mut framer = Framer::new();
    let mut seen = Vec::new();
    framer.push(&frame[..50]);
    assert!(
        framer.next_event().is_none(),
        "an incomplete candidate waits"
    );
    framer.finish();
    framer.push(&frame);
    while let Some(event) = framer.next_event() {
        seen.push(match event {
            Event::Frame(f) => (f.offset, f.bytes.len(), true),
            Event::Response(r) => (r.offset, r.bytes.len(), false),
            Event::Prompt(s) | Event::Unknown(s) => (s.offset, s.bytes.len(), false),
        });
    }
    // The first 50 bytes are unknown: the candidate cannot complete across the link loss.
    assert_eq!(seen, [(0, 50, false), (50, 104, true)]);
    assert_eq!(framer.bytes_pushed(), 154);
}

#[test]
fn unknown_runs_are_split_at_the_cap_independently_of_chunking() {
    let data = vec![b'x'; 3 * MAX_UNKNOWN_RUN + 5];
    let whole = frame_whole(&data);
    let sizes: Vec<usize> = whole.events.iter().map(|e| e.bytes().len()).collect();
    assert_eq!(
        sizes,
        [MAX_UNKNOWN_RUN, MAX_UNKNOWN_RUN, MAX_UNKNOWN_RUN, 5]
    );
    assert_eq!(frame_chunked(&data, [7, 4096, 1, 3000]), whole);
}

#[test]
fn memory_stays_bounded_on_pathological_input() {
    // Runs of sync characters that never complete: `#` without LF, `<OK` without LF, binary headers
    // claiming the largest length. The buffer never holds more than one candidate plus one run.
    let block = 0x4000;
    let patterns: [&[u8]; 4] = [
        b"#",
        b"<OK",
        &[0xAA, 0x44, 0x12, 0x1C, 0, 0, 0, 0, 0xD0, 0x7F],
        b"[COM",
    ];
    for pattern in patterns {
        let data: Vec<u8> = pattern.iter().copied().cycle().take(1 << 18).collect();
        let mut framer = Framer::new();
        let mut total = 0;
        for piece in data.chunks(block) {
            framer.push(piece);
            while let Some(event) = framer.next_event() {
                total += match event {
                    Event::Frame(f) => f.bytes.len(),
                    Event::Response(r) => r.bytes.len(),
                    Event::Prompt(s) | Event::Unknown(s) => s.bytes.len(),
                };
            }
            assert!(
                framer.buffered() <= MAX_FRAME + MAX_UNKNOWN_RUN + block,
                "{pattern:02x?}: {}",
                framer.buffered()
            );
        }
        framer.finish();
        while let Some(event) = framer.next_event() {
            if let Event::Frame(_) = event {
                panic!("no frame in {pattern:02x?}");
            }
            total += match event {
                Event::Frame(f) => f.bytes.len(),
                Event::Response(r) => r.bytes.len(),
                Event::Prompt(s) | Event::Unknown(s) => s.bytes.len(),
            };
        }
        assert_eq!(total, data.len(), "{pattern:02x?}");
    }
}

#[test]
fn frames_carry_stream_offsets_across_pushes() {
    let frame = long_frame(42, 0, &[1; 72]);
    let data = [b"junk".as_slice(), &frame, b"\r\n<OK\r\n", &frame].concat();
    let framed = frame_chunked(&data, [3, 50, 2, 60, 1, 1]);
    let offsets: Vec<(u64, usize)> = framed
        .events
        .iter()
        .map(|e| (e.offset(), e.bytes().len()))
        .collect();
    assert_eq!(offsets, [(0, 4), (4, 104), (108, 2), (110, 5), (115, 104)]);
    assert!(matches!(
        framed.events[3],
        Owned::Response {
            form: ResponseForm::Abbreviated,
            ..
        }
    ));
    assert!(matches!(
        framed.events[4],
        Owned::Frame {
            format: Format::Binary,
            ..
        }
    ));
}
