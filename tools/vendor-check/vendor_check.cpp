// A developer check of the virtual SDH2 against the vendor's own driver, SDHLibrary-CPP.
//
// This file is ours; the library and its headers are not part of this repository (see
// README.md here). run.sh builds this client against a library directory you supply and points
// it at `sdh2 emulate`. What it checks:
//   - N connections through cSDH::OpenTCP (the library's connect sequence and settings read),
//     then N more through cSDH::OpenRS232 with a device format string on the emulator's
//     joint-controller pseudo-terminal, as the ROS schunk_sdh node opens the hand,
//   - the actual angles sent back as targets (the library range-checks them),
//   - every 10th connection: SetAxisTargetAngle + MoveAxis(All, sequential), after which the
//     axes must be within 0.5 deg of their targets (the library only sleeps the reported time),
//   - enable/disable, the combined set-target/get-actual, states, Stop, Close,
//   - the tactile controller over the emulator's pseudo-terminal: info, 6 matrices, 30 frames.
// It prints one line per finding and exits 0 when everything passed, 1 otherwise.

#include "sdh.h"
#include "dsa.h"
#include "sdhexception.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include <sys/time.h>

USING_NAMESPACE_SDH

static double now_s()
{
    struct timeval tv;
    gettimeofday( &tv, NULL );
    return tv.tv_sec + tv.tv_usec * 1e-6;
}

static int failures = 0;

static void fail( char const* what, int k, char const* detail )
{
    ++failures;
    std::printf( "FAIL %s (connection %d): %s\n", what, k, detail );
}

// How a session reaches the joint controller: TCP (host, port) or, as the ROS schunk_sdh node
// does with sdhdevicetype:=RS232, OpenRS232( pts, 115200, 1, "/dev/pts/%d" ) on the
// emulator's pseudo-terminal.
struct Link
{
    char const* host;
    int port;
    int pts;  // >= 0: RS232 over /dev/pts/<pts>
};

// One client session; returns false on an exception.
static bool session( Link const& link, int k, double* worst_short_deg )
{
    cSDH hand( false, false, 0 );
    try
    {
        if ( link.pts >= 0 )
            hand.OpenRS232( link.pts, 115200, 1.0, "/dev/pts/%d" );
        else
            hand.OpenTCP( link.host, link.port, 1.0 );
        if ( k == 0 )
            std::printf( "firmware %s, library %s\n", hand.GetFirmwareRelease(),
                         hand.GetLibraryRelease() );
        hand.SetController( cSDH::eCT_POSE );
        hand.SetAxisEnable( hand.All, 1.0 );

        // Actual angles straight back as targets: refused by the library if out of range.
        std::vector<double> actual = hand.GetAxisActualAngle( hand.all_axes );
        hand.SetAxisTargetAngle( hand.all_axes, actual );
        std::vector<double> got = hand.SetAxisTargetGetAxisActualAngle( hand.all_axes, actual );
        if ( got.size() != actual.size() )
            fail( "set target, get actual", k, "wrong length" );

        if ( k % 10 == 0 )
        {
            // Open the fingers wider (away from the cylinder), thumb parked.
            double goal_a[] = { 90.0, -35.0, 35.0, -90.0, 0.0, -35.0, 35.0, 0.0 };
            std::vector<double> goal( goal_a, goal_a + 8 );
            hand.SetAxisTargetAngle( hand.all_axes, goal );
            double t0 = now_s();
            double t = hand.MoveAxis( hand.All, true );
            double took = now_s() - t0;
            std::vector<double> after = hand.GetAxisActualAngle( hand.all_axes );
            double worst = 0.0;
            for ( int i = 0; i < 7; ++i )
                worst = std::max( worst, std::fabs( after[i] - goal[i] ) );
            *worst_short_deg = std::max( *worst_short_deg, worst );
            std::printf( "sequential move: reported %.3f s, returned after %.3f s, "
                         "farthest axis %.3f deg from its target\n", t, took, worst );
            if ( worst > 0.5 )
                fail( "sequential move", k, "an axis is more than 0.5 deg from its target" );
            std::vector<cSDH::eAxisState> st = hand.GetAxisActualState( hand.all_axes );
            for ( int i = 0; i < 7; ++i )
                if ( st[i] == cSDH::eAS_POSITIONING )
                    fail( "state after sequential move", k, "still POSITIONING" );
        }
        hand.Stop();
        hand.Close();
        return true;
    }
    catch ( cSDHLibraryException* e )
    {
        fail( "session", k, e->what() );
        delete e;
        return false;
    }
}

// The tactile controller as the ROS node opens it: cDSA( 0, dsadevicenum, dsadevicestring ).
static void tactile( int pts )
{
    try
    {
        cDSA dsa( 0, pts, "/dev/pts/%d" );
        cDSA::sControllerInfo const& ci = dsa.GetControllerInfo();
        cDSA::sSensorInfo const& si = dsa.GetSensorInfo();
        std::printf( "tactile: controller sw R%u serial %u, %u matrices:", unsigned( ci.sw_version ),
                     unsigned( ci.serial_no ), unsigned( si.nb_matrices ) );
        int cells = 0;
        for ( int m = 0; m < si.nb_matrices; ++m )
        {
            cDSA::sMatrixInfo const& mi = dsa.GetMatrixInfo( m );
            std::printf( " %ux%u", unsigned( mi.cells_x ), unsigned( mi.cells_y ) );
            cells += mi.cells_x * mi.cells_y;
        }
        std::printf( " (%d cells)\n", cells );
        if ( si.nb_matrices != 6 || cells != 486 )
            fail( "tactile layout", 0, "not 6 matrices / 486 cells" );
        dsa.SetFramerate( 30, true );
        unsigned long first = 0, last = 0;
        double t0 = now_s();
        for ( int i = 0; i < 30; ++i )
        {
            cDSA::sTactileSensorFrame const& f = dsa.UpdateFrame();
            if ( i == 0 )
                first = f.timestamp;
            last = f.timestamp;
        }
        double took = now_s() - t0;
        std::printf( "tactile: 30 frames in %.2f s (%.1f frames/s), timestamps %lu..%lu ms\n",
                     took, 29.0 / took, first, last );
        if ( last <= first )
            fail( "tactile timestamps", 0, "not increasing" );
        dsa.SetFramerate( 0, true, false );
        dsa.Close();
    }
    catch ( cSDHLibraryException* e )
    {
        fail( "tactile", 0, e->what() );
        delete e;
    }
}

static void connections( Link const& link, int n, char const* name )
{
    int ok = 0;
    double worst = 0.0;
    for ( int k = 0; k < n; ++k )
        ok += session( link, k, &worst ) ? 1 : 0;
    std::printf( "%s connections: %d of %d passed; sequential moves: farthest axis %.3f deg "
                 "short\n", name, ok, n, worst );
}

int main( int argc, char** argv )
{
    if ( argc < 4 )
    {
        std::fprintf( stderr, "usage: %s HOST SDH_PORT PTS_NUMBER [CONNECTIONS [SDH_PTS_NUMBER]]\n",
                      argv[0] );
        return 2;
    }
    char const* host = argv[1];
    int port = std::atoi( argv[2] );
    int pts = std::atoi( argv[3] );
    int n = argc > 4 ? std::atoi( argv[4] ) : 100;
    int sdh_pts = argc > 5 ? std::atoi( argv[5] ) : -1;
    Link tcp = { host, port, -1 };
    connections( tcp, n, "TCP" );
    if ( sdh_pts >= 0 )
    {
        Link rs232 = { host, port, sdh_pts };
        connections( rs232, n, "RS232 (/dev/pts)" );
    }
    tactile( pts );
    std::printf( "%s: %d failure(s)\n", failures ? "FAILED" : "PASSED", failures );
    return failures ? 1 : 0;
}
