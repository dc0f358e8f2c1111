"""What the scripts that write SBS-1 logs share (soak-hostile.py, encounter-replay.py):
timestamps as receivers write them and one airborne position message (MSG,3)."""
import datetime

LAT0, LON0 = 40.774548, -79.959237  # KBTP's scene origin (the default weights' scene)


def stamp(t):
    """The date and time fields of feed time t (s since the epoch, UTC)."""
    d = datetime.datetime.fromtimestamp(t, datetime.timezone.utc)
    return d.strftime("%Y/%m/%d"), d.strftime("%H:%M:%S.%f")[:12]


def msg3(hexid, t, lat, lon, alt):
    """An airborne position message, newline included."""
    d, h = stamp(t)
    return f"MSG,3,1,1,{hexid},1,{d},{h},{d},{h},,{alt:.0f},,,{lat:.6f},{lon:.6f},,,0,0,0,0\n"
