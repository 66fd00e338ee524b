/* Failing stand-ins for the PEAK CAN driver functions the prebuilt SDHLibrary-CPP links
 * against. The check uses TCP and a pseudo-terminal only; any CAN call fails. */
#include <stddef.h>

void *LINUX_CAN_Open(const char *name, int flags) { (void)name; (void)flags; return NULL; }
unsigned int CAN_Init(void *h, unsigned short btr, int type) { (void)h; (void)btr; (void)type; return 1u; }
unsigned int CAN_Close(void *h) { (void)h; return 1u; }
unsigned int CAN_MsgFilter(void *h, unsigned int from, unsigned int to, int type) { (void)h; (void)from; (void)to; (void)type; return 1u; }
unsigned int CAN_ResetFilter(void *h) { (void)h; return 1u; }
unsigned int LINUX_CAN_Read_Timeout(void *h, void *msg, int us) { (void)h; (void)msg; (void)us; return 1u; }
unsigned int LINUX_CAN_Write_Timeout(void *h, void *msg, int us) { (void)h; (void)msg; (void)us; return 1u; }
int nGetLastError(void) { return -1; }
