/* supervisor.pml — a SPIN model of gpt::core::Supervisor::step() (GPT
 * profile; Fig. 3.6, §3.3.4, with the safety additions of DESIGN §9.4–§9.10).
 *
 * One loop iteration is one control tick: the environment picks every input
 * (gait, link, fresh frame, pattern fault, command, runaway, non-finite
 * value, loop stall, device fault, reel sensors, tether evidence), then one
 * d_step applies step() in the C++ order: (1) Motor Error, (1b) loop stall
 * and device fault, (2) the command, (3) the automatic transitions (skipped
 * when the command changed the state), then decide() computes the outputs,
 * and the timers advance by one tick.
 *
 * Time is counted in ticks against small caps that stand for the seconds of
 * the parameters (their ratio does not matter to the properties): EP_CAP the
 * episode bound single_stance_cap_s + double_support_cap_s, SS_CAP and
 * DS_CAP the stance caps (the learned bounds can be shorter: `early`), TM_CAP
 * the Resisting Timer, REL_T brake.release_time_s, RAMP_T t_r. The seed's
 * Stop (brake.release_time_s = 0) is explored too (`release_zero`).
 *
 * Every state change is GO(from, to, trigger): SPIN asserts that it is a row
 * of the C++ table (IS_ROW, gpt/core/transitions.hpp, written by
 * gpt::core::promela_table() into table.pml), and a unit test checks that
 * the GO statements here are exactly the table's rows. After every tick SPIN
 * asserts that the outputs are allowed for the state (OUT_OK).
 */
#include "table.pml"

#define EP_CAP 6
#define SS_CAP 3
#define DS_CAP 2
#define TM_CAP 2
#define REL_T 2
#define RAMP_T 1

/* gait: what the switches show (Ron·URoff, Ron·URon, Roff·URon, Roff·URoff) */
#define G_SINGLE 0
#define G_DOUBLE 1
#define G_UR 2
#define G_NONE 3
/* phase of a resisting episode (Supervisor::track_phase) */
#define P_NONE 0
#define P_SINGLE 1
#define P_DOUBLE 2
#define P_OTHER 3
/* commands */
#define C_NONE 0
#define C_START 1
#define C_STOP 2
#define C_REEL 3
#define C_MRSTART 4
#define C_MRSTOP 5
/* tick faults (exclusive) */
#define F_NONE 0
#define F_RUNAWAY 1
#define F_NONFINITE 2
#define F_GAP 3
/* reel sensor events, in the order step() tries them */
#define R_NONE 0
#define R_STALE 1
#define R_DONE 2
#define R_TIMEOUT 3
#define R_TENSION 4
#define R_PULLED 5
#define R_STALL 6

byte st = IDLE;
byte brake = B_OFF;
byte motor = M_OFF;
bool release_zero;          /* brake.release_time_s = 0 (the seed's Stop) */
/* Supervisor members */
bool releasing, stop_pending, motor_off, bound_latch, backend_fault;
byte ep, tm, ph, phase, rel;
/* inputs of the tick (reset after it, so they do not grow the state space) */
byte gait, cmd, fault, rev;
bool link, fresh, pattern, dev, tether, tension_high, early, enc_stale, pull, recoil;
/* locals of one tick */
bool changed, brake_was_on, cmd_ok;
byte before, now_phase;

#define GO(f, t, g) assert(st == f && IS_ROW(f, t, g)); st = t; \
  if :: (t != NONRES) -> releasing = false; stop_pending = false; motor_off = false :: else -> skip fi; \
  if :: (t == RES && f != RT) -> ep = 0 :: else -> skip fi; \
  if :: (t == RT) -> tm = 0 :: else -> skip fi

#define BRAKE_ON (st == RES || st == RT || (st == NONRES && releasing && rel > 0))
#define RESISTING (st == RES || st == RT)
/* begin_release() from Resisting or the Resisting Timer (the brake is on) */
#define RELEASE_BEGUN if :: !release_zero -> releasing = true; rel = REL_T :: else -> releasing = false; rel = 0 fi

/* Only the inputs that matter in the present state are chosen (the others
 * keep their neutral value), which keeps the state space small. */
inline pick_inputs() {
  if
  :: (st == NONRES || st == RES || st == RT) ->
     if :: link = false; gait = G_NONE
        :: link = true; gait = G_SINGLE :: link = true; gait = G_DOUBLE
        :: link = true; gait = G_UR :: link = true; gait = G_NONE fi;
     if :: pattern = false :: pattern = true fi;
     if :: enc_stale = false :: enc_stale = true fi;
     if :: st == RT -> if :: fresh = true :: fresh = false fi :: else -> skip fi;
     if :: st == RES -> if :: early = false :: early = true fi :: else -> skip fi;
     /* the cable pulled with the brake off for the window (kFaultFreePull) */
     if :: st == NONRES -> if :: pull = false :: pull = true fi :: else -> skip fi;
     /* the held cable pulls the person back: load cell below its peak, shaft standing */
     if :: st == RES -> if :: recoil = false :: recoil = true fi :: else -> skip fi;
     if :: cmd = C_NONE :: cmd = C_STOP fi
  :: st == IDLE ->
     if :: cmd = C_NONE :: cmd = C_START :: cmd = C_REEL; if :: tether = false :: tether = true fi
        :: cmd = C_MRSTART; if :: tension_high = false :: tension_high = true fi fi
  :: st == REEL ->
     if :: cmd = C_NONE :: cmd = C_STOP fi;
     if :: rev = R_NONE :: rev = R_STALE :: rev = R_DONE :: rev = R_TIMEOUT :: rev = R_TENSION :: rev = R_PULLED
        :: rev = R_STALL fi
  :: st == MREEL ->
     if :: cmd = C_NONE :: cmd = C_STOP :: cmd = C_MRSTOP fi;
     if :: rev = R_NONE :: rev = R_STALE :: rev = R_TENSION :: rev = R_PULLED fi
  :: else -> skip  /* Motor Error: nothing it does depends on the inputs */
  fi;
  /* one fault at most per tick (they are tried in this order anyway) */
  if
  :: st != MERR -> if :: fault = F_NONE :: fault = F_RUNAWAY :: fault = F_NONFINITE :: fault = F_GAP :: dev = true fi
  :: else -> skip
  fi
}

inline clear_inputs() {
  gait = 0; cmd = 0; fault = 0; rev = 0;
  link = false; fresh = false; pattern = false; dev = false; tether = false; tension_high = false;
  early = false; enc_stale = false; pull = false; recoil = false;
  changed = false; brake_was_on = false; cmd_ok = false; before = 0; now_phase = 0
}

/* Supervisor::on_non_finite(): outputs off, Idle (Motor Error stays). */
inline non_finite() {
  if
  :: st == NONRES -> GO(NONRES, IDLE, T_NonFinite)
  :: st == RES -> GO(RES, IDLE, T_NonFinite)
  :: st == RT -> GO(RT, IDLE, T_NonFinite)
  :: st == REEL -> GO(REEL, IDLE, T_NonFinite)
  :: st == MREEL -> GO(MREEL, IDLE, T_NonFinite)
  :: else -> skip
  fi
}

inline runaway() {
  if
  :: st == IDLE -> GO(IDLE, MERR, T_Runaway)
  :: st == NONRES -> GO(NONRES, MERR, T_Runaway)
  :: st == RES -> GO(RES, MERR, T_Runaway)
  :: st == RT -> GO(RT, MERR, T_Runaway)
  :: st == REEL -> GO(REEL, MERR, T_Runaway)
  :: st == MREEL -> GO(MREEL, MERR, T_Runaway)
  :: else -> skip
  fi
}

inline tick_gap() {
  if
  :: st == NONRES -> GO(NONRES, IDLE, T_TickGap)
  :: st == RES -> GO(RES, IDLE, T_TickGap)
  :: st == RT -> GO(RT, IDLE, T_TickGap)
  :: st == REEL -> GO(REEL, IDLE, T_TickGap)
  :: st == MREEL -> GO(MREEL, IDLE, T_TickGap)
  :: else -> skip
  fi
}

inline device_fault() {
  if
  :: (BRAKE_ON && !release_zero) ->
     if
     :: !stop_pending ->
        if
        :: st == RES -> GO(RES, NONRES, T_DeviceFault); RELEASE_BEGUN
        :: st == RT -> GO(RT, NONRES, T_DeviceFault); RELEASE_BEGUN
        :: else -> skip  /* a release already runs: it goes on */
        fi
     :: else -> skip
     fi;
     stop_pending = true;
     motor_off = true
  :: else ->
     if
     :: !stop_pending ->
        if
        :: st == NONRES -> GO(NONRES, IDLE, T_DeviceFault)
        :: st == RES -> GO(RES, IDLE, T_DeviceFault)
        :: st == RT -> GO(RT, IDLE, T_DeviceFault)
        :: st == REEL -> GO(REEL, IDLE, T_DeviceFault)
        :: st == MREEL -> GO(MREEL, IDLE, T_DeviceFault)
        :: else -> skip
        fi
     :: else -> skip
     fi
  fi
}

/* command_allowed_in() and the supervisor's own refusals */
inline command() {
  cmd_ok = false;
  if
  :: cmd == C_START || cmd == C_REEL || cmd == C_MRSTART ->
     cmd_ok = (st == IDLE && !backend_fault);
     if :: cmd == C_REEL && tether -> cmd_ok = false :: else -> skip fi;
     if :: cmd == C_MRSTART && tension_high -> cmd_ok = false :: else -> skip fi
  :: cmd == C_STOP -> cmd_ok = (st != IDLE && st != MERR)
  :: cmd == C_MRSTOP -> cmd_ok = (st == MREEL)
  :: else -> skip
  fi;
  if
  :: cmd_ok && cmd == C_START -> GO(IDLE, NONRES, T_Start); bound_latch = false
  :: cmd_ok && cmd == C_REEL -> GO(IDLE, REEL, T_Reel)
  :: cmd_ok && cmd == C_MRSTART -> GO(IDLE, MREEL, T_ManualReelStart)
  :: cmd_ok && cmd == C_MRSTOP -> GO(MREEL, IDLE, T_ManualReelStop)
  :: cmd_ok && cmd == C_STOP ->
     if
     :: (BRAKE_ON && !release_zero) ->
        if
        :: !stop_pending ->
           if
           :: st == RES -> GO(RES, NONRES, T_Stop); RELEASE_BEGUN
           :: st == RT -> GO(RT, NONRES, T_Stop); RELEASE_BEGUN
           :: else -> skip
           fi
        :: else -> skip
        fi;
        stop_pending = true
     :: else ->
        if
        :: st == NONRES -> GO(NONRES, IDLE, T_Stop)
        :: st == RES -> GO(RES, IDLE, T_Stop)
        :: st == RT -> GO(RT, IDLE, T_Stop)
        :: st == REEL -> GO(REEL, IDLE, T_Stop)
        :: st == MREEL -> GO(MREEL, IDLE, T_Stop)
        :: else -> skip
        fi
     fi
  :: else -> skip
  fi
}

inline track_phase() {
  if
  :: RESISTING ->
     if
     :: !link -> now_phase = P_NONE
     :: link && gait == G_SINGLE -> now_phase = P_SINGLE
     :: link && gait == G_DOUBLE -> now_phase = P_DOUBLE
     :: else -> now_phase = P_OTHER
     fi;
     if :: now_phase != phase -> phase = now_phase; ph = 0 :: else -> skip fi
  :: else -> phase = P_NONE
  fi
}

inline automatic() {
  if
  :: st == NONRES ->
     if
     :: stop_pending ->
        if :: (!releasing || rel == 0) -> GO(NONRES, IDLE, T_ReleaseDone) :: else -> skip fi
     :: !stop_pending && pull && !BRAKE_ON -> GO(NONRES, IDLE, T_FreePull)
     :: !stop_pending && !(pull && !BRAKE_ON) && link && gait == G_SINGLE && !bound_latch && !pattern ->
        GO(NONRES, RES, T_GaitResist)
     :: else -> skip
     fi
  :: st == RES ->
     if
     :: ep >= EP_CAP -> GO(RES, NONRES, T_EpisodeBound); RELEASE_BEGUN; bound_latch = true  /* episode-bound-res */
     :: else ->
        if
        :: !link || gait == G_NONE -> GO(RES, RT, T_GaitLost)
        :: link && gait == G_UR -> GO(RES, NONRES, T_GaitRelease)
        :: link && gait != G_UR && gait != G_NONE && pattern -> GO(RES, NONRES, T_PatternFault); RELEASE_BEGUN
        :: link && gait != G_UR && gait != G_NONE && !pattern && phase == P_SINGLE && (ph >= SS_CAP || (early && ph >= 1)) ->
           GO(RES, NONRES, T_SingleStanceBound); RELEASE_BEGUN; bound_latch = true
        :: link && gait != G_UR && gait != G_NONE && !pattern && phase == P_DOUBLE && (ph >= DS_CAP || (early && ph >= 1)) ->
           GO(RES, NONRES, T_DoubleSupportBound); RELEASE_BEGUN
        :: link && gait != G_UR && gait != G_NONE && !pattern &&
           !(phase == P_SINGLE && (ph >= SS_CAP || (early && ph >= 1))) &&
           !(phase == P_DOUBLE && (ph >= DS_CAP || (early && ph >= 1))) && recoil ->
           GO(RES, NONRES, T_Recoil); RELEASE_BEGUN; bound_latch = true
        :: else -> skip
        fi
     fi
  :: st == RT ->
     if
     :: ep >= EP_CAP -> GO(RT, NONRES, T_EpisodeBound); RELEASE_BEGUN; bound_latch = true  /* episode-bound-rt */
     :: else ->
        if
        :: link && fresh && pattern -> GO(RT, NONRES, T_PatternFault); RELEASE_BEGUN
        :: link && fresh && !pattern && (gait == G_SINGLE || gait == G_DOUBLE) -> GO(RT, RES, T_TimerResist)
        :: link && fresh && !pattern && gait == G_UR -> GO(RT, NONRES, T_TimerRelease)
        :: !(link && fresh && (pattern || gait != G_NONE)) && tm >= TM_CAP ->
           GO(RT, NONRES, T_TimerExpired); releasing = true; rel = RAMP_T
        :: else -> skip
        fi
     fi
  :: st == REEL ->
     if
     :: rev == R_STALE -> GO(REEL, IDLE, T_EncoderStale)
     :: rev == R_DONE -> GO(REEL, IDLE, T_ReelDone)
     :: rev == R_TIMEOUT -> GO(REEL, IDLE, T_ReelTimeout)
     :: rev == R_TENSION -> GO(REEL, IDLE, T_ReelTension)
     :: rev == R_PULLED -> GO(REEL, IDLE, T_ReelPulled)
     :: rev == R_STALL -> GO(REEL, IDLE, T_ReelStall)
     :: else -> skip
     fi
  :: st == MREEL ->
     if
     :: rev == R_STALE -> GO(MREEL, IDLE, T_EncoderStale)
     :: rev == R_TENSION -> GO(MREEL, IDLE, T_ReelTension)
     :: rev == R_PULLED -> GO(MREEL, IDLE, T_ReelPulled)
     :: else -> skip  /* Manual Reel: no stall check, the operator judges */
     fi
  :: else -> skip
  fi
}

/* Supervisor::decide() */
inline decide() {
  brake = B_OFF;
  motor = M_OFF;
  if
  :: st == NONRES ->
     if :: (enc_stale || motor_off) -> motor = M_OFF :: else -> motor = M_FC fi;
     if :: (releasing && rel > 0) -> brake = B_RELEASE :: else -> releasing = false fi
  :: RESISTING ->
     brake = B_RESIST;
     if :: enc_stale -> motor = M_OFF :: else -> motor = M_FC fi
  :: st == REEL || st == MREEL -> motor = M_REEL
  :: st == MERR -> brake = B_LOCK
  :: else -> skip
  fi;
  assert(OUT_OK(st, brake, motor))
}

inline advance() {
  if :: RESISTING && ep < EP_CAP -> ep++ :: else -> skip fi;
  if :: st == RT && tm < TM_CAP -> tm++ :: else -> skip fi;
  if :: RESISTING && ph < SS_CAP -> ph++ :: else -> skip fi;
  if :: releasing && rel > 0 -> rel-- :: else -> skip fi;
  if :: !RESISTING -> ep = 0; ph = 0; phase = P_NONE :: else -> skip fi;
  if :: st != RT -> tm = 0 :: else -> skip fi
}

active proctype supervisor() {
  if :: release_zero = false :: release_zero = true fi;
  do
  :: atomic { pick_inputs() };
     d_step {
       if
       :: fault == F_NONFINITE -> non_finite()  /* the Controller's non-finite tick: no step() */
       :: else ->
          if :: st != MERR && fault == F_RUNAWAY -> runaway() :: else -> skip fi;
          if
          :: st != MERR ->
             backend_fault = dev;
             if
             :: fault == F_GAP && st != IDLE -> tick_gap()
             :: fault != F_GAP && dev && st != IDLE -> device_fault()
             :: else -> skip
             fi;
             before = st;
             command();
             changed = (st != before);
             track_phase();
             if :: bound_latch && gait != G_SINGLE -> bound_latch = false :: else -> skip fi;
             if :: !changed -> automatic() :: else -> skip fi
          :: else -> skip  /* Motor Error: every command rejected */
          fi
       fi;
       decide();
       advance();
       clear_inputs()
     }
  od
}

/* The properties (each checked by `pan -a -N <name>`). */
ltl motor_error_absorbing { [] ((st == MERR) -> [] (st == MERR)) }
ltl brake_off_idle_reeling { [] ((st == IDLE || st == REEL || st == MREEL) -> (brake == B_OFF)) }
ltl motor_reels_only_reeling { [] ((motor == M_REEL) -> (st == REEL || st == MREEL)) }
ltl resisting_ends { [] ((st == RES || st == RT) -> <> !(st == RES || st == RT)) }
ltl stop_reaches_idle { [] (stop_pending -> <> (st == IDLE || st == MERR)) }
