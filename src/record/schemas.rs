//! JSON Schemas of the decoded topics, one constant per record type (recording.md §1.4).
//!
//! Keywords are limited to `title`, `description`, `type`, `properties`, `required`, `items`, `enum`,
//! `minItems`/`maxItems` and `additionalProperties`; there is no `$ref` (`header` is written inline,
//! through the macros below, so every schema is self-contained for Foxglove and Python `jsonschema`).
//! Every field is required; optional values are nullable. `packmap.*` schemas forbid extra properties;
//! `foxglove.*` schemas allow them, for the time fields. `tests/golden/schemas/` holds the reviewed copies.

/// The §1.3 time fields.
macro_rules! time_properties {
    () => {
        r#""gps_week":{"type":["integer","null"]},"gps_seconds":{"type":["number","null"]},"time_status":{"type":"string"},"time_status_code":{"type":["integer","null"]},"host_time_ns":{"type":"integer"},"time_source":{"type":"string","enum":["receiver","host"]}"#
    };
}

macro_rules! time_required {
    () => {
        r#""gps_week","gps_seconds","time_status","time_status_code","host_time_ns","time_source""#
    };
}

/// The §1.5 `header` object, inline.
macro_rules! header_property {
    () => {
        r#""header":{"type":"object","properties":{"message":{"type":"string"},"message_id":{"type":"integer"},"format":{"type":"string","enum":["binary","short_binary","ascii","oem3"]},"port":{"type":"string"},"sequence":{"type":["integer","null"]},"idle_time_pct":{"type":["number","null"]},"receiver_status":{"type":["integer","null"]},"sw_version":{"type":["integer","null"]}},"required":["message","message_id","format","port","sequence","idle_time_pct","receiver_status","sw_version"],"additionalProperties":false}"#
    };
}

macro_rules! foxglove_time {
    ($name:literal) => {
        concat!(
            r#"""#,
            $name,
            r#"":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}},"required":["sec","nsec"],"additionalProperties":false}"#
        )
    };
}

/// The BESTPOS body fields shared by `/gnss/bestpos` and `/gnss/markpos`.
macro_rules! bestpos_properties {
    () => {
        r#""solution_status":{"type":"string"},"solution_status_code":{"type":"integer"},"position_type":{"type":"string"},"position_type_code":{"type":"integer"},"latitude_deg":{"type":"number"},"longitude_deg":{"type":"number"},"height_msl_m":{"type":"number"},"undulation_m":{"type":"number"},"datum_id":{"type":"integer"},"latitude_sigma_m":{"type":"number"},"longitude_sigma_m":{"type":"number"},"height_sigma_m":{"type":"number"},"base_station_id":{"type":["string","null"]},"differential_age_s":{"type":["number","null"]},"solution_age_s":{"type":["number","null"]},"sats_tracked":{"type":["integer","null"]},"sats_in_solution":{"type":["integer","null"]},"sats_l1_in_solution":{"type":["integer","null"]},"sats_multi_in_solution":{"type":["integer","null"]},"extended_solution_status":{"type":["integer","null"]},"galileo_beidou_signal_mask":{"type":["integer","null"]},"gps_glonass_signal_mask":{"type":["integer","null"]}"#
    };
}

macro_rules! bestpos_required {
    () => {
        r#""header","solution_status","solution_status_code","position_type","position_type_code","latitude_deg","longitude_deg","height_msl_m","undulation_m","datum_id","latitude_sigma_m","longitude_sigma_m","height_sigma_m","base_station_id","differential_age_s","solution_age_s","sats_tracked","sats_in_solution","sats_l1_in_solution","sats_multi_in_solution","extended_solution_status","galileo_beidou_signal_mask","gps_glonass_signal_mask""#
    };
}

/// `foxglove.LocationFix` plus the §1.3 fields (`/gnss/fix`).
pub(crate) const LOCATION_FIX: &str = concat!(
    r#"{"title":"foxglove.LocationFix","description":"A navigation satellite fix (BESTPOS, SOL_COMPUTED only); altitude ellipsoidal, covariance diagonal ENU","type":"object","properties":{"#,
    foxglove_time!("timestamp"),
    r#","frame_id":{"type":"string"},"latitude":{"type":"number"},"longitude":{"type":"number"},"altitude":{"type":"number"},"position_covariance":{"type":"array","items":{"type":"number"},"minItems":9,"maxItems":9},"position_covariance_type":{"type":"integer","enum":[0,1,2,3]},"#,
    time_properties!(),
    r#","position_type":{"type":"string"},"solution_status":{"type":"string"}},"required":["timestamp","frame_id","latitude","longitude","altitude","position_covariance","position_covariance_type","#,
    time_required!(),
    r#","position_type","solution_status"],"additionalProperties":true}"#
);

/// `packmap.BestPos` (`/gnss/bestpos`).
pub(crate) const BEST_POS: &str = concat!(
    r#"{"title":"packmap.BestPos","description":"A BESTPOS log (OEM3: POSB), fields it lacks null","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    ",",
    bestpos_properties!(),
    r#"},"required":["#,
    time_required!(),
    ",",
    bestpos_required!(),
    r#"],"additionalProperties":false}"#
);

/// `packmap.MarkPos` (`/gnss/markpos`).
pub(crate) const MARK_POS: &str = concat!(
    r#"{"title":"packmap.MarkPos","description":"A MARKxPOS log: the position extrapolated to the mark; header time is the mark time","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    ",",
    bestpos_properties!(),
    r#","mark_input":{"type":"string"},"mark_number":{"type":["integer","null"]}},"required":["#,
    time_required!(),
    ",",
    bestpos_required!(),
    r#","mark_input","mark_number"],"additionalProperties":false}"#
);

/// `packmap.CameraMark` (`/camera/mark`).
pub(crate) const CAMERA_MARK: &str = concat!(
    r#"{"title":"packmap.CameraMark","description":"A MARKxTIME log; gps_* is the GPS event time (receiver seconds minus clock offset)","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    r#","mark_input":{"type":"string"},"mark_number":{"type":"integer"},"receiver_week":{"type":"integer"},"receiver_seconds":{"type":"number"},"clock_offset_s":{"type":"number"},"clock_offset_sigma_s":{"type":"number"},"utc_offset_s":{"type":"number"},"clock_status":{"type":"string"},"clock_status_code":{"type":"integer"},"exposure_offset_s":{"type":"number"},"exposure_gps_seconds":{"type":"number"}},"required":["#,
    time_required!(),
    r#","header","mark_input","mark_number","receiver_week","receiver_seconds","clock_offset_s","clock_offset_sigma_s","utc_offset_s","clock_status","clock_status_code","exposure_offset_s","exposure_gps_seconds"],"additionalProperties":false}"#
);

/// `packmap.AttitudeRecord` (`/attitude/record`).
pub(crate) const ATTITUDE_RECORD: &str = concat!(
    r#"{"title":"packmap.AttitudeRecord","description":"A compass record or fragment re-framed from pass-through bytes; gps_* is the first byte's receiver time","type":"object","properties":{"#,
    time_properties!(),
    r#","decoder":{"type":"string"},"source_port":{"type":"string"},"record_number":{"type":"integer"},"record_text":{"type":"string"},"valid":{"type":"boolean"},"status":{"type":"string"},"warning":{"type":"boolean"},"provisional":{"type":"boolean"},"azimuth_deg":{"type":["number","null"]},"pitch_deg":{"type":["number","null"]},"roll_deg":{"type":["number","null"]},"raw":{"type":"object","additionalProperties":true},"last_byte_gps_seconds":{"type":["number","null"]},"timing":{"type":"string","enum":["anchor","fitted","back_to_back","upper_bound","after_gap"]},"timing_uncertainty_s":{"type":["number","null"]},"chunks":{"type":"integer"},"first_chunk_offset":{"type":"integer"},"chunk_tags":{"type":"array","items":{"type":"object","properties":{"gps_week":{"type":["integer","null"]},"gps_seconds":{"type":["number","null"]},"chunk_bytes":{"type":"integer"},"record_bytes":{"type":"integer"}},"required":["gps_week","gps_seconds","chunk_bytes","record_bytes"],"additionalProperties":false}}},"required":["#,
    time_required!(),
    r#","decoder","source_port","record_number","record_text","valid","status","warning","provisional","azimuth_deg","pitch_deg","roll_deg","raw","last_byte_gps_seconds","timing","timing_uncertainty_s","chunks","first_chunk_offset","chunk_tags"],"additionalProperties":false}"#
);

/// `packmap.ReceiverTime` (`/receiver/time`).
pub(crate) const RECEIVER_TIME: &str = concat!(
    r#"{"title":"packmap.ReceiverTime","description":"A TIME log: receiver clock model and UTC","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    r#","clock_status":{"type":"string"},"clock_status_code":{"type":"integer"},"clock_offset_s":{"type":"number"},"clock_offset_sigma_s":{"type":"number"},"utc_offset_s":{"type":"number"},"utc_year":{"type":"integer"},"utc_month":{"type":"integer"},"utc_day":{"type":"integer"},"utc_hour":{"type":"integer"},"utc_minute":{"type":"integer"},"utc_ms":{"type":"integer"},"utc_status":{"type":"string"},"utc_status_code":{"type":"integer"},"leap_seconds_in_use":{"type":["integer","null"]}},"required":["#,
    time_required!(),
    r#","header","clock_status","clock_status_code","clock_offset_s","clock_offset_sigma_s","utc_offset_s","utc_year","utc_month","utc_day","utc_hour","utc_minute","utc_ms","utc_status","utc_status_code","leap_seconds_in_use"],"additionalProperties":false}"#
);

/// `packmap.ReceiverStatus` (`/receiver/status`).
pub(crate) const RECEIVER_STATUS: &str = concat!(
    r#"{"title":"packmap.ReceiverStatus","description":"An RXSTATUS log: error word and status groups","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    r#","error_word":{"type":"integer"},"status_words":{"type":"array","items":{"type":"object","properties":{"group":{"type":"string"},"status":{"type":"integer"},"priority_mask":{"type":"integer"},"set_mask":{"type":"integer"},"clear_mask":{"type":"integer"}},"required":["group","status","priority_mask","set_mask","clear_mask"],"additionalProperties":false}}},"required":["#,
    time_required!(),
    r#","header","error_word","status_words"],"additionalProperties":false}"#
);

/// `packmap.ReceiverVersion` (`/receiver/version`).
pub(crate) const RECEIVER_VERSION: &str = concat!(
    r#"{"title":"packmap.ReceiverVersion","description":"A VERSION log: one entry per component","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    r#","components":{"type":"array","items":{"type":"object","properties":{"type":{"type":"string"},"type_code":{"type":"integer"},"model":{"type":"string"},"psn":{"type":"string"},"hw_version":{"type":"string"},"sw_version":{"type":"string"},"boot_version":{"type":"string"},"compile_date":{"type":"string"},"compile_time":{"type":"string"}},"required":["type","type_code","model","psn","hw_version","sw_version","boot_version","compile_date","compile_time"],"additionalProperties":false}}},"required":["#,
    time_required!(),
    r#","header","components"],"additionalProperties":false}"#
);

/// `packmap.CommandResponse` (`/receiver/response`).
pub(crate) const COMMAND_RESPONSE: &str = concat!(
    r#"{"title":"packmap.CommandResponse","description":"One command attempt and the receiver's answer","type":"object","properties":{"#,
    time_properties!(),
    r#","phase":{"type":"string","enum":["baud_discovery","setup","reconnect","operator"]},"index":{"type":"integer"},"command":{"type":"string"},"attempt":{"type":"integer"},"sent_host_time_ns":{"type":"integer"},"outcome":{"type":"string","enum":["ok","error","timeout","late"]},"response":{"type":["string","null"]},"prompt":{"type":["string","null"]},"latency_ms":{"type":["number","null"]},"baud":{"type":"integer"}},"required":["#,
    time_required!(),
    r#","phase","index","command","attempt","sent_host_time_ns","outcome","response","prompt","latency_ms","baud"],"additionalProperties":false}"#
);

/// `foxglove.Log` plus the §1.3 fields (`/packmap/log`).
pub(crate) const LOG: &str = concat!(
    r#"{"title":"foxglove.Log","description":"A daemon log message (levels 1 DEBUG to 5 FATAL)","type":"object","properties":{"#,
    foxglove_time!("timestamp"),
    r#","level":{"type":"integer","enum":[0,1,2,3,4,5]},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer"},"#,
    time_properties!(),
    r#"},"required":["timestamp","level","message","name","file","line","#,
    time_required!(),
    r#"],"additionalProperties":true}"#
);

/// `packmap.Stats` (`/packmap/stats`).
pub(crate) const STATS: &str = concat!(
    r#"{"title":"packmap.Stats","description":"The daemon's counters, every stats interval","type":"object","properties":{"#,
    time_properties!(),
    r#","uptime_s":{"type":"number"},"segment":{"type":"string"},"link_up":{"type":"boolean"},"baud":{"type":"integer"},"reconnects":{"type":"integer"},"bytes_total":{"type":"integer"},"bytes_interval":{"type":"integer"},"frames_ok":{"type":"integer"},"crc_errors":{"type":"integer"},"unknown_bytes":{"type":"integer"},"responses":{"type":"integer"},"by_message":{"type":"object","additionalProperties":{"type":"integer"}},"marks":{"type":"integer"},"attitude_hz":{"type":"number"},"queue_bytes":{"type":"integer"},"queue_peak_bytes":{"type":"integer"},"decode_suspended":{"type":"boolean"},"undecoded_bytes":{"type":"integer"},"durable_lag_max_ms":{"type":"number"},"fsync_max_ms":{"type":"number"},"durability_overruns":{"type":"integer"},"disk_free_bytes":{"type":"integer"},"host_minus_gps_ms":{"type":["number","null"]},"cpu_s":{"type":"number"},"rss_bytes":{"type":"integer"}},"required":["#,
    time_required!(),
    r#","uptime_s","segment","link_up","baud","reconnects","bytes_total","bytes_interval","frames_ok","crc_errors","unknown_bytes","responses","by_message","marks","attitude_hz","queue_bytes","queue_peak_bytes","decode_suspended","undecoded_bytes","durable_lag_max_ms","fsync_max_ms","durability_overruns","disk_free_bytes","host_minus_gps_ms","cpu_s","rss_bytes"],"additionalProperties":false}"#
);

/// The INS solution fields shared by `/ins/pva` and `/ins/markpva` (recording.md §1.5 "INS").
macro_rules! ins_solution_properties {
    () => {
        r#""ins_status":{"type":"string"},"ins_status_code":{"type":"integer"},"latitude_deg":{"type":"number"},"longitude_deg":{"type":"number"},"height_m":{"type":"number"},"north_velocity_mps":{"type":"number"},"east_velocity_mps":{"type":"number"},"up_velocity_mps":{"type":"number"},"roll_deg":{"type":"number"},"pitch_deg":{"type":"number"},"azimuth_deg":{"type":"number"}"#
    };
}

macro_rules! ins_solution_required {
    () => {
        r#""ins_status","ins_status_code","latitude_deg","longitude_deg","height_m","north_velocity_mps","east_velocity_mps","up_velocity_mps","roll_deg","pitch_deg","azimuth_deg""#
    };
}

/// The nine INS σ as an object (nullable where `$null` says so).
macro_rules! ins_sigma_object {
    ($types:literal) => {
        concat!(
            r#""sigma":{"type":"#,
            $types,
            r#","properties":{"latitude_m":{"type":"number"},"longitude_m":{"type":"number"},"height_m":{"type":"number"},"north_velocity_mps":{"type":"number"},"east_velocity_mps":{"type":"number"},"up_velocity_mps":{"type":"number"},"roll_deg":{"type":"number"},"pitch_deg":{"type":"number"},"azimuth_deg":{"type":"number"}},"required":["latitude_m","longitude_m","height_m","north_velocity_mps","east_velocity_mps","up_velocity_mps","roll_deg","pitch_deg","azimuth_deg"],"additionalProperties":false}"#
        )
    };
}

/// `packmap.InsPva` (`/ins/pva`).
pub(crate) const INS_PVA: &str = concat!(
    r#"{"title":"packmap.InsPva","description":"An INS solution (INSPVA, INSPVAS, INSPVAX): ellipsoidal height, attitude of the vehicle frame, azimuth from true north; INSPVAX adds position type, undulation and sigma","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    ",",
    ins_solution_properties!(),
    r#","position_type":{"type":["string","null"]},"position_type_code":{"type":["integer","null"]},"undulation_m":{"type":["number","null"]},"#,
    ins_sigma_object!(r#"["object","null"]"#),
    r#","extended_status":{"type":["integer","null"]},"time_since_update_s":{"type":["integer","null"]}},"required":["#,
    time_required!(),
    r#","header","#,
    ins_solution_required!(),
    r#","position_type","position_type_code","undulation_m","sigma","extended_status","time_since_update_s"],"additionalProperties":false}"#
);

/// `packmap.InsStdDev` (`/ins/stdev`).
pub(crate) const INS_STDEV: &str = concat!(
    r#"{"title":"packmap.InsStdDev","description":"An INSSTDEV log: the sigma of the INS solution (m, m/s, deg)","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    ",",
    ins_sigma_object!(r#""object""#),
    r#","extended_status":{"type":"integer"},"time_since_update_s":{"type":"integer"}},"required":["#,
    time_required!(),
    r#","header","sigma","extended_status","time_since_update_s"],"additionalProperties":false}"#
);

/// `packmap.MarkPva` (`/ins/markpva`).
pub(crate) const MARK_PVA: &str = concat!(
    r#"{"title":"packmap.MarkPva","description":"A MARK1PVA or MARK2PVA log: the INS solution at the mark; gps_* is the mark time of the body","type":"object","properties":{"#,
    time_properties!(),
    ",",
    header_property!(),
    r#","mark_input":{"type":"string"},"mark_number":{"type":["integer","null"]},"#,
    ins_solution_properties!(),
    r#"},"required":["#,
    time_required!(),
    r#","header","mark_input","mark_number","#,
    ins_solution_required!(),
    r#"],"additionalProperties":false}"#
);

/// `foxglove.PoseInFrame` plus the §1.3 fields (`/ins/pose`).
pub(crate) const POSE_IN_FRAME: &str = concat!(
    r#"{"title":"foxglove.PoseInFrame","description":"The INS pose in frame ecef (WGS84 ECEF, m); the orientation rotates vehicle-frame vectors into ECEF","type":"object","properties":{"#,
    foxglove_time!("timestamp"),
    r#","frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"],"additionalProperties":false},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}},"required":["x","y","z","w"],"additionalProperties":false}},"required":["position","orientation"],"additionalProperties":false},"#,
    time_properties!(),
    r#","ins_status":{"type":"string"}},"required":["timestamp","frame_id","pose","#,
    time_required!(),
    r#","ins_status"],"additionalProperties":true}"#
);
